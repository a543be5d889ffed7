#include "sphswe/core/particle_store.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace sphswe {

ParticleStore::ParticleStore(std::string set_name, FieldRegistry registry)
    : set_name_(std::move(set_name)), registry_(std::move(registry)) {
  for (const FieldInfo& info : registry_.fields()) {
    arena_of_.push_back(info.access);
    const bool hot = info.access == FieldAccess::hot;
    const auto slot = static_cast<std::uint32_t>(hot ? hot_count_++ : cold_count_++);
    slot_.push_back(slot);
    (info.carried ? (hot ? carried_hot_ : carried_cold_) : (hot ? uncarried_hot_ : uncarried_cold_)).push_back(slot);
  }
  grow(simd_width);
}

void ParticleStore::grow(std::size_t min_capacity) {
  // Capacity is a multiple of the SIMD batch (and so of 64 bytes for doubles on AVX-512; of
  // 8 reals in any case), keeping every field's start aligned.
  const std::size_t quantum = std::max<std::size_t>(simd_width, buffer_alignment / sizeof(real));
  std::size_t new_capacity = std::max(min_capacity, capacity_ + capacity_ / 2);
  new_capacity = (new_capacity + quantum - 1) / quantum * quantum;
  if (new_capacity <= capacity_) return;

  auto regrow = [&](AlignedBuffer<real>& arena, std::size_t fields) {
    AlignedBuffer<real> bigger(fields * new_capacity);
    for (std::size_t s = 0; s < fields && size_ > 0; ++s)
      std::memcpy(bigger.data() + s * new_capacity, arena.data() + s * capacity_, size_ * sizeof(real));
    arena = std::move(bigger);
  };
  regrow(hot_, hot_count_);
  regrow(cold_, cold_count_);
  AlignedBuffer<ParticleId> bigger_ids(new_capacity);
  if (size_ != 0) std::memcpy(bigger_ids.data(), ids_.data(), size_ * sizeof(ParticleId));
  ids_ = std::move(bigger_ids);
  scratch_hot_.reset(hot_count_ * new_capacity);
  scratch_cold_.reset(cold_count_ * new_capacity);
  scratch_ids_.reset(new_capacity);
  removal_mark_.resize(new_capacity, 0);
  capacity_ = new_capacity;
  fill_padding(size_, capacity_);
}

void ParticleStore::fill_padding(std::size_t from, std::size_t to) {
  for (FieldId f = 0; f < registry_.size(); ++f)
    std::fill(field_pointer(f) + from, field_pointer(f) + to, registry_.info(f).padding_value);
}

std::size_t ParticleStore::append(std::size_t count) {
  const std::size_t first = size_;
  const std::size_t new_size = size_ + count;
  if (round_up_to_batch(new_size) + simd_width > capacity_) grow(round_up_to_batch(new_size) + simd_width);
  for (std::size_t k = first; k < new_size; ++k) {
    ids_[k] = next_id_++;
    removal_mark_[k] = 0;
  }
  fill_padding(first, round_up_to_batch(new_size) + simd_width);  // the new particles and the lanes after them
  size_ = new_size;
  index_of_stale_ = true;
  return first;
}

std::size_t ParticleStore::append_copies(std::span<const ParticleIndex> sources) {
  for (ParticleIndex k : sources)
    if (k >= size_) throw std::out_of_range("particle store: copy of an index past the end");
  const std::vector<ParticleIndex> from(sources.begin(), sources.end());  // survives a regrow
  const std::size_t first = append(from.size());
  for (FieldId f = 0; f < registry_.size(); ++f) {
    real* data = field_pointer(f);
    for (std::size_t k = 0; k < from.size(); ++k) data[first + k] = data[from[k]];
  }
  return first;
}

void ParticleStore::mark_for_removal(std::size_t index) {
  if (index >= size_) throw std::out_of_range("particle store: removal of index past the end");
  if (removal_mark_[index] == 0) {
    removal_mark_[index] = 1;
    ++marked_count_;
  }
}

void ParticleStore::remove_marked() {
  if (marked_count_ == 0) return;
  std::vector<ParticleIndex> keep;
  keep.reserve(size_ - marked_count_);
  for (std::size_t k = 0; k < size_; ++k)
    if (removal_mark_[k] == 0) keep.push_back(static_cast<ParticleIndex>(k));
  apply_permutation(keep);
}

void ParticleStore::apply_permutation(std::span<const ParticleIndex> new_to_old) {
  const std::size_t new_size = new_to_old.size();
  if (new_size + marked_count_ != size_)
    throw std::logic_error("particle store: permutation length does not match the unmarked particles");
#ifdef SPHSWE_DEBUG_CHECKS
  std::vector<std::uint8_t> seen(size_, 0);
  for (ParticleIndex old : new_to_old)
    if (old >= size_ || seen[old]++ || removal_mark_[old])
      throw std::logic_error("particle store: permutation is not a bijection onto unmarked particles");
#endif
  // Gather each arena's fields into scratch, then swap: one read and one write per value.
  auto permute_field = [&](const real* src, real* dst) {
    // Prefetch a few gathers ahead: a scattered old order otherwise stalls on each miss.
    constexpr std::size_t ahead = 64;
    const std::size_t prefetched = new_size > ahead ? new_size - ahead : 0;
    std::size_t k = 0;
    for (; k < prefetched; ++k) {
      __builtin_prefetch(src + new_to_old[k + ahead]);
      dst[k] = src[new_to_old[k]];
    }
    for (; k < new_size; ++k) dst[k] = src[new_to_old[k]];
  };
  // The fields are independent: tasks of whole fields (a 2D store holds some sixty), each task
  // at least some 16k values, so a small store (a reach of a few hundred particles) stays serial.
  // Uncarried fields (FieldInfo::carried = false) are not moved: after the swap they hold what
  // the target arena held.
  const std::size_t fields_per_task = std::max<std::size_t>(1, (std::size_t{1} << 14) / std::max<std::size_t>(new_size, 1));
  auto permute_arena = [&](AlignedBuffer<real>& arena, AlignedBuffer<real>& scratch, const std::vector<std::uint32_t>& carried,
                           [[maybe_unused]] const std::vector<std::uint32_t>& stale) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, carried.size(), fields_per_task),
                      [&](const tbb::blocked_range<std::size_t>& block) {
                        for (std::size_t k = block.begin(); k != block.end(); ++k)
                          permute_field(arena.data() + carried[k] * capacity_, scratch.data() + carried[k] * capacity_);
                      });
    std::swap(arena, scratch);
#ifdef SPHSWE_DEBUG_CHECKS
    for (std::uint32_t slot : stale) std::fill_n(arena.data() + slot * capacity_, new_size, std::numeric_limits<real>::quiet_NaN());
#endif
  };
  permute_arena(hot_, scratch_hot_, carried_hot_, uncarried_hot_);
  permute_arena(cold_, scratch_cold_, carried_cold_, uncarried_cold_);
  for (std::size_t k = 0; k < new_size; ++k) scratch_ids_[k] = ids_[new_to_old[k]];
  std::swap(ids_, scratch_ids_);
  std::fill(removal_mark_.begin(), removal_mark_.end(), 0);
  marked_count_ = 0;
  size_ = new_size;
  // Only the lanes a vector loop may read: the rest of the capacity was the whole sort's largest
  // single cost (a broadcast store over some sixty fields, 1.3 % of a 2D channel's profile);
  // append() pads what it adds.
  fill_padding(size_, padded_size());
  ++order_generation_;
  index_of_stale_ = true;
}

void ParticleStore::rebuild_index_of() const {
  index_of_id_.assign(next_id_, no_particle);
  for (std::size_t k = 0; k < size_; ++k) index_of_id_[ids_[k]] = static_cast<ParticleIndex>(k);
  index_of_stale_ = false;
}

std::optional<std::size_t> ParticleStore::index_of(ParticleId id) const {
  if (index_of_stale_) rebuild_index_of();
  if (id >= index_of_id_.size() || index_of_id_[id] == no_particle) return std::nullopt;
  return index_of_id_[id];
}

}  // namespace sphswe

#pragma once
// Structure-of-arrays particle storage.
//
// Layout: every registered field is one contiguous run of `capacity()` reals, 64-byte
// aligned. Hot fields share one arena and cold fields another:
//
//   hot arena : [ x0 x1 ... x(cap-1) | y0 ... | h0 ... | ... ]   (FieldAccess::hot)
//   cold arena: [ zb0 ...            | Q0 ... | ... ]            (FieldAccess::cold)
//   ids       : [ id0 id1 ... ]  stable 64-bit identities, never reused
//
// capacity() >= padded_size() = round_up_to_batch(size()) + simd_width, so a SIMD load that
// starts at any index < size() stays inside the buffer. Lanes at index in [size(),
// padded_size()) hold the field's padding value (a sentinel: far-away position, zero mass);
// beyond that the capacity holds anything.
//
// The store owns the order of particles: the only ways to reorder are apply_permutation()
// (used by the neighbour search's Morton sort) and remove_marked(), both of which move every
// carried field (FieldInfo::carried, all but declared scratch) and the ids together, so no
// field can be forgotten.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sphswe/core/aligned_buffer.hpp"
#include "sphswe/core/field_registry.hpp"

namespace sphswe {

using ParticleId = std::uint64_t;
using ParticleIndex = std::uint32_t;
inline constexpr ParticleIndex no_particle = ~ParticleIndex{0};

class ParticleStore {
 public:
  /// `set_name` is the HDF5 group ("particles1d", "particles2d"); the registry is fixed from here on.
  ParticleStore(std::string set_name, FieldRegistry registry);

  const std::string& set_name() const noexcept { return set_name_; }
  const FieldRegistry& registry() const noexcept { return registry_; }
  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return capacity_; }
  /// Extent a vector loop may read: size rounded up to the SIMD batch, plus one batch.
  std::size_t padded_size() const noexcept { return round_up_to_batch(size_) + simd_width; }

  /// Field values, padded_size() long (index >= size() is padding).
  real* data(FieldId field) noexcept { return field_pointer(field); }
  const real* data(FieldId field) const noexcept { return const_cast<ParticleStore*>(this)->field_pointer(field); }
  std::span<real> field(FieldId f) noexcept { return {data(f), size_}; }
  std::span<const real> field(FieldId f) const noexcept { return {data(f), size_}; }
  std::span<const ParticleId> ids() const noexcept { return {ids_.data(), size_}; }

  /// Appends `count` particles with fresh ids and every field at its padding value;
  /// returns the index of the first. The caller fills in the fields.
  std::size_t append(std::size_t count);

  /// Appends copies of the given particles (every field), with fresh ids; returns the index
  /// of the first copy. Particle splitting and buffer layers start from such copies.
  std::size_t append_copies(std::span<const ParticleIndex> sources);

  /// Flags a particle for removal; it keeps its slot (and its fields) until remove_marked()
  /// or the next apply_permutation(), which drop it, so indices stay valid within a step.
  void mark_for_removal(std::size_t index);
  bool is_marked(std::size_t index) const noexcept { return removal_mark_[index] != 0; }
  std::size_t marked_count() const noexcept { return marked_count_; }
  const std::uint8_t* removal_marks() const noexcept { return removal_mark_.data(); }
  /// Drops marked particles, keeping the order of the others.
  void remove_marked();

  /// Reorders to `new_to_old` (entry k = old index of the particle that goes to k). It must
  /// list every unmarked particle exactly once and no marked one; marked particles are dropped.
  void apply_permutation(std::span<const ParticleIndex> new_to_old);

  /// Current index of a particle id, or nullopt if it was removed (or never existed).
  std::optional<std::size_t> index_of(ParticleId id) const;
  /// Counts reorderings; caches holding particle indices compare it to know they are stale.
  std::uint64_t order_generation() const noexcept { return order_generation_; }

 private:
  real* field_pointer(FieldId field) noexcept {  // inline: called in per-particle code
    AlignedBuffer<real>& arena = arena_of_[field] == FieldAccess::hot ? hot_ : cold_;
    return arena.data() + static_cast<std::size_t>(slot_[field]) * capacity_;
  }
  void grow(std::size_t min_capacity);
  void fill_padding(std::size_t from, std::size_t to);  ///< every field at its padding value on [from, to)
  void rebuild_index_of() const;

  std::string set_name_;
  FieldRegistry registry_;
  std::vector<std::uint32_t> slot_;     ///< field -> slot within its arena
  std::vector<FieldAccess> arena_of_;   ///< field -> arena
  std::size_t hot_count_ = 0, cold_count_ = 0;
  std::vector<std::uint32_t> carried_hot_, carried_cold_;  ///< the slots a reorder moves
  std::vector<std::uint32_t> uncarried_hot_, uncarried_cold_;  ///< the others
  AlignedBuffer<real> hot_, cold_, scratch_hot_, scratch_cold_;  ///< scratch: permutation targets
  AlignedBuffer<ParticleId> ids_, scratch_ids_;
  std::vector<std::uint8_t> removal_mark_;
  std::size_t size_ = 0, capacity_ = 0, marked_count_ = 0;
  ParticleId next_id_ = 0;
  std::uint64_t order_generation_ = 0;
  mutable std::vector<ParticleIndex> index_of_id_;  ///< id -> index, rebuilt lazily
  mutable bool index_of_stale_ = true;
};

}  // namespace sphswe

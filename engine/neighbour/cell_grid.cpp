#include "sphswe/neighbour/cell_grid.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "sphswe/neighbour/morton.hpp"

namespace sphswe {
namespace {

constexpr int block_bits = 2;  // 4x4 cells per Morton block
constexpr std::uint64_t block_mask = (1u << block_bits) - 1;
constexpr std::int64_t max_cell_coordinate = (std::int64_t{1} << 30) - 1;

std::uint64_t key_2d(std::uint32_t cx, std::uint32_t cy) noexcept {
  return (morton_encode(cx >> block_bits, cy >> block_bits) << (2 * block_bits)) |
         ((cy & block_mask) << block_bits) | (cx & block_mask);
}

}  // namespace

void CellGrid::cell_coordinates(real x, real y, std::int64_t& cx, std::int64_t& cy) const noexcept {
  cx = static_cast<std::int64_t>(std::floor((x - origin_x_) * inv_cell_size_));
  cy = dimension_ == 2 ? static_cast<std::int64_t>(std::floor((y - origin_y_) * inv_cell_size_)) : 0;
}

std::uint64_t CellGrid::key_of_cell(std::int64_t cx, std::int64_t cy) const noexcept {
  if (cx < 0 || cy < 0 || cx > max_cell_coordinate || cy > max_cell_coordinate) return ~std::uint64_t{0};
  return dimension_ == 1 ? static_cast<std::uint64_t>(cx)
                         : key_2d(static_cast<std::uint32_t>(cx), static_cast<std::uint32_t>(cy));
}

std::uint64_t CellGrid::key_of_point(real x, real y) const noexcept {
  std::int64_t cx, cy;
  cell_coordinates(x, y, cx, cy);
  return key_of_cell(cx, cy);
}

void CellGrid::bin(int dimension, const real* x, const real* y, std::size_t n, real cell_size,
                   const std::uint8_t* removal_marks) {
  if (dimension != 1 && dimension != 2) throw std::logic_error("cell grid: dimension must be 1 or 2");
  if (!(cell_size > 0) || !std::isfinite(cell_size)) throw std::logic_error("cell grid: cell size must be positive");
  dimension_ = dimension;
  cell_size_ = cell_size;
  inv_cell_size_ = 1 / cell_size;

  // The origin sits one cell below the lowest particle, so that every neighbour cell of an
  // occupied cell has non-negative coordinates.
  real min_x = std::numeric_limits<real>::max(), min_y = min_x;
  for (std::size_t i = 0; i < n; ++i) {
    if (removal_marks && removal_marks[i]) continue;
    min_x = std::min(min_x, x[i]);
    if (dimension == 2) min_y = std::min(min_y, y[i]);
  }
  origin_x_ = n ? min_x - cell_size : 0;
  origin_y_ = (n && dimension == 2) ? min_y - cell_size : 0;

  keys_.resize(n);
  new_to_old_.resize(n);
  std::size_t count = 0;
  std::uint64_t max_key = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (removal_marks && removal_marks[i]) continue;
    const std::uint64_t key = key_of_point(x[i], dimension == 2 ? y[i] : 0);
    if (key == ~std::uint64_t{0})
      throw std::runtime_error("cell grid: particle " + std::to_string(i) + " at " + std::to_string(x[i]) +
                               " is more than 2^30 cells (cell size " + std::to_string(cell_size) +
                               " m) from the lowest particle at " + std::to_string(origin_x_ + cell_size));
    keys_[count] = key;
    new_to_old_[count] = static_cast<ParticleIndex>(i);
    max_key = std::max(max_key, key);
    ++count;
  }
  keys_.resize(count);
  new_to_old_.resize(count);
  radix_sort(count, max_key);

  cell_keys_.clear();
  cell_start_.clear();
  for (std::size_t k = 0; k < count; ++k) {
    if (k == 0 || keys_[k] != keys_[k - 1]) {
      cell_keys_.push_back(keys_[k]);
      cell_start_.push_back(static_cast<ParticleIndex>(k));
    }
  }
  cell_start_.push_back(static_cast<ParticleIndex>(count));
  build_neighbour_ranges();
}

void CellGrid::radix_sort(std::size_t count, std::uint64_t max_key) {
  // LSD radix sort of (key, index), 11-bit digits, all histograms in one pass over the keys.
  constexpr int digit_bits = 11;
  constexpr std::size_t buckets = std::size_t{1} << digit_bits;
  const int key_bits = max_key == 0 ? 1 : 64 - std::countl_zero(max_key);
  const int passes = (key_bits + digit_bits - 1) / digit_bits;
  std::vector<std::array<ParticleIndex, buckets>> histogram(passes);
  for (auto& h : histogram) h.fill(0);
  for (std::size_t k = 0; k < count; ++k)
    for (int p = 0; p < passes; ++p) ++histogram[p][(keys_[k] >> (p * digit_bits)) & (buckets - 1)];

  keys_scratch_.resize(count);
  index_scratch_.resize(count);
  for (int p = 0; p < passes; ++p) {
    auto& offsets = histogram[p];
    if (std::find(offsets.begin(), offsets.end(), static_cast<ParticleIndex>(count)) != offsets.end())
      continue;  // every key has the same digit: this pass would be the identity
    ParticleIndex running = 0;
    for (auto& c : offsets) running += std::exchange(c, running);
    const int shift = p * digit_bits;
    for (std::size_t k = 0; k < count; ++k) {
      const ParticleIndex slot = offsets[(keys_[k] >> shift) & (buckets - 1)]++;
      keys_scratch_[slot] = keys_[k];
      index_scratch_[slot] = new_to_old_[k];
    }
    keys_.swap(keys_scratch_);
    new_to_old_.swap(index_scratch_);
  }
}

std::size_t CellGrid::find_cell_near(std::uint64_t key, std::size_t hint) const noexcept {
  // Neighbour cells are mostly a few ranks away in block-Morton order: gallop from the hint
  // (exponential search), then bisect the bracket, instead of bisecting all cells.
  const std::size_t cells = cell_keys_.size();
  std::size_t first, last;  // key lies in [first, last)
  if (cell_keys_[hint] < key) {
    std::size_t below = hint, step = 1, probe = hint + 1;
    while (probe < cells && cell_keys_[probe] < key) {
      below = probe;
      step *= 2;
      probe = hint + step;
    }
    first = below + 1;
    last = std::min(probe + 1, cells);
  } else {
    std::size_t at_or_above = hint, step = 1;
    first = 0;
    while (step <= hint) {
      const std::size_t probe = hint - step;
      if (cell_keys_[probe] < key) {
        first = probe + 1;
        break;
      }
      at_or_above = probe;
      step *= 2;
    }
    last = at_or_above + 1;
  }
  auto it = std::lower_bound(cell_keys_.begin() + first, cell_keys_.begin() + last, key);
  return (it != cell_keys_.begin() + last && *it == key) ? static_cast<std::size_t>(it - cell_keys_.begin()) : cells;
}

std::size_t CellGrid::find_cell(std::uint64_t key) const noexcept {
  auto it = std::lower_bound(cell_keys_.begin(), cell_keys_.end(), key);
  return (it != cell_keys_.end() && *it == key) ? static_cast<std::size_t>(it - cell_keys_.begin()) : cell_count();
}

void CellGrid::build_neighbour_ranges() {
  const std::size_t cells = cell_count();
  // Cell coordinates back from the keys.
  cell_x_.resize(cells);
  cell_y_.resize(cells);
  std::int64_t max_x = 0, max_y = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    const std::uint64_t key = cell_keys_[c];
    if (dimension_ == 1) {
      cell_x_[c] = static_cast<std::uint32_t>(key);
      cell_y_[c] = 0;
    } else {
      std::uint32_t bx, by;
      morton_decode(key >> (2 * block_bits), bx, by);
      cell_x_[c] = (bx << block_bits) | static_cast<std::uint32_t>(key & block_mask);
      cell_y_[c] = (by << block_bits) | static_cast<std::uint32_t>((key >> block_bits) & block_mask);
    }
    max_x = std::max<std::int64_t>(max_x, cell_x_[c]);
    max_y = std::max<std::int64_t>(max_y, cell_y_[c]);
  }
  // Neighbour lookup: a dense row-major table of occupied-cell ranks over the bounding box
  // when that box is not much larger than the particle count (the usual case), else a
  // galloping search from the cell's own rank (a river in a large, mostly dry box).
  const std::size_t nx = static_cast<std::size_t>(max_x) + 2, ny = static_cast<std::size_t>(max_y) + 2;
  const bool dense = nx * ny <= 8 * (cell_start_.back() + 1) + (std::size_t{1} << 20);
  if (dense) {
    dense_rank_.assign(nx * ny, ~std::uint32_t{0});
    for (std::size_t c = 0; c < cells; ++c)
      dense_rank_[static_cast<std::size_t>(cell_y_[c]) * nx + cell_x_[c]] = static_cast<std::uint32_t>(c);
  } else {
    dense_rank_.clear();
  }
  // At most 3 (1D) or 9 (2D) ranges per cell before merging: fill a fixed-stride table in
  // parallel, then compact.
  const std::size_t stride = dimension_ == 1 ? 3 : 9;
  range_table_.resize(cells * stride);
  range_used_.resize(cells);
  IndexRange* const table = range_table_.data();
  std::uint32_t* const used = range_used_.data();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      const std::int64_t cx = cell_x_[c], cy = cell_y_[c];
      std::uint32_t neighbours[9];
      std::uint32_t n = 0;
      const int dy_lo = dimension_ == 2 ? -1 : 0, dy_hi = dimension_ == 2 ? 1 : 0;
      for (int dy = dy_lo; dy <= dy_hi; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::int64_t x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0) continue;
          std::size_t nc;
          if (dx == 0 && dy == 0) nc = c;
          else if (dense) nc = dense_rank_[static_cast<std::size_t>(y) * nx + static_cast<std::size_t>(x)];
          else nc = find_cell_near(key_of_cell(x, y), c);
          if (nc < cells) neighbours[n++] = static_cast<std::uint32_t>(nc);
        }
      // Ranks in key order are ranges in memory order; insertion sort of at most 9.
      for (std::uint32_t a = 1; a < n; ++a)
        for (std::uint32_t b = a; b > 0 && neighbours[b - 1] > neighbours[b]; --b) std::swap(neighbours[b - 1], neighbours[b]);
      IndexRange* out = table + c * stride;
      std::uint32_t merged = 0;
      for (std::uint32_t k = 0; k < n; ++k) {
        const IndexRange range = cell(neighbours[k]);
        if (merged > 0 && out[merged - 1].end == range.begin) out[merged - 1].end = range.end;
        else out[merged++] = range;
      }
      used[c] = merged;
    }
  });
  range_offset_.resize(cells + 1);
  range_offset_[0] = 0;
  for (std::size_t c = 0; c < cells; ++c) range_offset_[c + 1] = range_offset_[c] + used[c];
  ranges_.resize(range_offset_[cells]);
  for (std::size_t c = 0; c < cells; ++c)
    std::copy_n(table + c * stride, used[c], ranges_.data() + range_offset_[c]);
}

IndexRange CellGrid::particles_in_key_range(std::uint64_t key_lo, std::uint64_t key_hi) const noexcept {
  const auto first = std::lower_bound(cell_keys_.begin(), cell_keys_.end(), key_lo);
  const auto last = std::upper_bound(cell_keys_.begin(), cell_keys_.end(), key_hi);
  if (first >= last) return {0, 0};
  return {cell_start_[static_cast<std::size_t>(first - cell_keys_.begin())],
          cell_start_[static_cast<std::size_t>(last - cell_keys_.begin())]};
}

real CellGrid::mean_ranges_per_cell() const noexcept {
  return cell_count() ? static_cast<real>(ranges_.size()) / static_cast<real>(cell_count()) : 0;
}

}  // namespace sphswe

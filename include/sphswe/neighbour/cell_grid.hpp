#pragma once
// Cell binning for the neighbour search, in 1D (chainage) and 2D.
//
// Cells are squares (segments in 1D) of side `cell_size` >= the largest search radius plus a
// skin. Occupied cells are ordered by a key:
//   1D: key = cell index along the axis.
//   2D: key = morton(cx/4, cy/4) * 16 + (cy%4)*4 + cx%4,
//       i.e. Z-order over 4x4 blocks of cells and row-major inside a block, so the three cells
//       of one row around a cell are usually adjacent in memory and merge into one range
//       (ANCHORS.md practice 5: Morton locality between blocks, contiguous ranges inside).
// bin() sorts particles by key with an LSD radix sort (count, exclusive scan, scatter per
// 11-bit digit; stable) and records, for every occupied cell, its particle range and the
// merged contiguous ranges of its 3 (1D) or 3x3 (2D) neighbourhood in the sorted order.
// After bin(), the ranges refer to the order given by permutation(): the particle store must
// apply it (NeighbourSearch does both).
#include <cstdint>
#include <span>
#include <vector>

#include "sphswe/core/particle_store.hpp"

namespace sphswe {

struct IndexRange {
  ParticleIndex begin = 0, end = 0;
  std::size_t size() const noexcept { return end - begin; }
};

class CellGrid {
 public:
  /// Bins the first n particles at (x, y) (y ignored in 1D). Particles flagged in
  /// `removal_marks` (may be null) are left out of the permutation, so they disappear when
  /// the store applies it.
  void bin(int dimension, const real* x, const real* y, std::size_t n, real cell_size,
           const std::uint8_t* removal_marks = nullptr);

  int dimension() const noexcept { return dimension_; }
  real cell_size() const noexcept { return cell_size_; }
  /// new_to_old: entry k is the pre-sort index of the particle that goes to sorted slot k.
  std::span<const ParticleIndex> permutation() const noexcept { return new_to_old_; }
  std::size_t cell_count() const noexcept { return cell_keys_.size(); }
  std::uint64_t cell_key(std::size_t cell) const noexcept { return cell_keys_[cell]; }
  IndexRange cell(std::size_t cell) const noexcept { return {cell_start_[cell], cell_start_[cell + 1]}; }
  /// Contiguous ranges (sorted order) holding every particle of the cell's neighbourhood.
  std::span<const IndexRange> neighbour_ranges(std::size_t cell) const noexcept {
    return {ranges_.data() + range_offset_[cell], ranges_.data() + range_offset_[cell + 1]};
  }
  /// Sorted-order index of the occupied cell with `key`, or cell_count() if empty.
  std::size_t find_cell(std::uint64_t key) const noexcept;
  /// Key of the cell holding point (x, y), using this binning's origin.
  std::uint64_t key_of_point(real x, real y) const noexcept;
  /// Integer cell coordinates of point (x, y) (y ignored in 1D), relative to the origin;
  /// may be negative for points outside the binned bounding box.
  void cell_coordinates(real x, real y, std::int64_t& cx, std::int64_t& cy) const noexcept;
  /// Key of integer cell coordinates, or ~0 when they fall outside the key space.
  std::uint64_t key_of_cell(std::int64_t cx, std::int64_t cy) const noexcept;
  /// Particles (sorted order) of all occupied cells with key_lo <= key <= key_hi: one
  /// contiguous range, since cells are stored in key order. In 1D that is an interval of the axis.
  IndexRange particles_in_key_range(std::uint64_t key_lo, std::uint64_t key_hi) const noexcept;
  /// Mean number of candidate ranges per cell (1 means perfectly contiguous neighbourhoods).
  real mean_ranges_per_cell() const noexcept;

 private:
  void radix_sort(std::size_t count, std::uint64_t max_key);
  std::size_t find_cell_near(std::uint64_t key, std::size_t hint) const noexcept;
  void build_neighbour_ranges();

  int dimension_ = 2;
  real cell_size_ = 1, inv_cell_size_ = 1, origin_x_ = 0, origin_y_ = 0;
  std::vector<std::uint64_t> keys_, keys_scratch_;
  std::vector<ParticleIndex> new_to_old_, index_scratch_;
  std::vector<std::uint64_t> cell_keys_;
  std::vector<ParticleIndex> cell_start_;
  std::vector<std::uint32_t> range_offset_;
  std::vector<IndexRange> ranges_;
  std::vector<IndexRange> range_table_;  ///< scratch: unmerged ranges, 3 or 9 per cell
  std::vector<std::uint32_t> range_used_;
  std::vector<std::uint32_t> cell_x_, cell_y_;  ///< integer coordinates of each occupied cell
  std::vector<std::uint32_t> dense_rank_;       ///< row-major (x, y) -> cell rank, when dense
};

}  // namespace sphswe

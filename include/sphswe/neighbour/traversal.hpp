#pragma once
// How pairs are traversed, kept apart from what happens for a pair (ANCHORS.md practice 7).
//
// Traversal is gather-only: each particle i walks the contiguous candidate ranges of its
// cell and accumulates into its own registers, so no two tasks write the same slot and no
// atomics are needed. Candidates are visited in SIMD batches of consecutive j; lanes past a
// range's end are masked off (their loads stay inside the padded buffers). The pair body
// itself must also reject candidates outside the kernel support (the kernels are zero there).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <span>
#include <vector>

#include "sphswe/neighbour/cell_grid.hpp"
#include "sphswe/simd/batch.hpp"

namespace sphswe {

template <class T>
inline constexpr std::size_t batch_width = 1;
template <>
inline constexpr std::size_t batch_width<real_batch> = real_batch::size;

/// Loads value j (scalar) or the batch starting at j (SIMD); j + width may pass size().
template <class T>
inline T load_at(const real* p, std::size_t j) noexcept {
  if constexpr (std::is_same_v<T, real>) return p[j];
  else return T::load_unaligned(p + j);
}

/// The batch 0, 1, 2, ... (each lane's index).
inline real_batch lane_indices() noexcept {
  alignas(64) static constexpr real lane_index[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  static_assert(real_batch::size <= 16);
  return real_batch::load_aligned(lane_index);
}

/// Lane mask "j0 + lane < end" for a batch of candidates starting at j0.
template <class T>
inline auto lanes_before(std::size_t j0, std::size_t end) noexcept {
  if constexpr (std::is_same_v<T, real>) return j0 < end;
  else return lane_indices() < T(static_cast<real>(end - j0));
}

/// Calls pair(j0, mask) for every candidate batch (T = real_batch) or candidate (T = real)
/// in `ranges`, where mask marks the lanes that are real candidates.
template <class T, class PairBody>
inline void for_each_candidate(std::span<const IndexRange> ranges, PairBody&& pair) {
  constexpr std::size_t width = batch_width<T>;
  for (const IndexRange& range : ranges) {
    std::size_t j = range.begin;
    for (; j + width <= range.end; j += width) pair(j, lanes_before<T>(j, j + width));
    if (j < range.end) pair(j, lanes_before<T>(j, range.end));
  }
}

/// As for_each_candidate in 2D, but a batch (or candidate) none of whose lanes lies within its
/// pair's support x max(h_i, h_j) is skipped: where every pair term is a kernel of h_i, h_j or
/// their mean, as in the 2D passes, a skipped batch would add exact zeros, so the sums are
/// bit-identical. The 3 x 3 cells of side 2.75 h hold about five candidates per pair inside a
/// support of 2 h. Each pair's own reach rather than the largest h anywhere: where h varies (a
/// dam break's two depths, a shore) that one reach kept every batch near the small-h particles
/// (the 2D dam break's rates took 35 % longer with it). The body still gets the range mask
/// only: whether a lane is within reach is its own business.
template <class T, class PairBody>
inline void for_each_candidate_within_2d(std::span<const IndexRange> ranges, const real* x, const real* y,
                                           const real* h, real xi, real yi, real hi, real support,
                                           PairBody&& pair) {
  const T reach_factor(support * (1 + 1e-12));  // a hair wide, as kernel_reach
  for_each_candidate<T>(ranges, [&](std::size_t j, const auto& lanes) {
    const T rx = T(xi) - load_at<T>(x, j), ry = T(yi) - load_at<T>(y, j);
    const T reach = reach_factor * xsimd::max(T(hi), load_at<T>(h, j));
    bool near;
    if constexpr (std::is_same_v<T, real>) near = lanes && rx * rx + ry * ry < reach * reach;
    else near = xsimd::any(lanes && (rx * rx + ry * ry < reach * reach));
    if (near) pair(j, lanes);
  });
}

/// Runs cell_body(cell) for every occupied cell, in parallel over blocks of consecutive
/// (Morton-ordered, hence compact) cells.
template <class CellBody>
inline void parallel_for_cells(const CellGrid& grid, CellBody&& cell_body, std::size_t grain = 32) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, grid.cell_count(), grain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t c = r.begin(); c != r.end(); ++c) cell_body(c);
                    });
}

/// Runs particle_body(i, candidate_ranges) for every binned particle, in parallel.
template <class ParticleBody>
inline void parallel_for_particles(const CellGrid& grid, ParticleBody&& particle_body, std::size_t grain = 32) {
  parallel_for_cells(
      grid,
      [&](std::size_t c) {
        const IndexRange own = grid.cell(c);
        const std::span<const IndexRange> candidates = grid.neighbour_ranges(c);
        for (ParticleIndex i = own.begin; i != own.end; ++i) particle_body(i, candidates);
      },
      grain);
}

/// Runs body(i0) for every batch of particles [i0, i0 + simd_width) up to `n`, in parallel: the
/// per-particle updates (predictor, corrector) a batch at a time. The last batch reaches into
/// the store's padding (ParticleStore::padded_size): the body masks what it writes
/// (lanes_before<real_batch>(i0, n)) or leaves padding lanes as it found them.
template <class Body>
inline void parallel_for_batches(std::size_t n, Body&& body) {
  const std::size_t batches = (n + real_batch::size - 1) / real_batch::size;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, batches, 256), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t b = range.begin(); b != range.end(); ++b) body(b * real_batch::size);
  });
}

// ---- 1D: vectorised over particles ----------------------------------------------------------
// In 1D the sorted order is the order along the axis, so the j-th neighbour of particle i sits
// at about i + k for the same few offsets k whichever i it is. A reach's pair passes therefore
// take batch_width consecutive particles i as the lanes and pair lane i with j = i + k, one
// offset at a time: about one batch a particle, as a per-particle walk trimmed to the pairs'
// reach took, but the accumulators are the particles' own lanes, so no horizontal sums, and
// what follows the pair loop (the renormalisation, switches and rates) runs a batch of
// particles at once too. With about five neighbours a 1D particle spent most of its time there
// (the moments pass: about 85 % of its samples outside the pair loop).

/// Per binned particle, the bounds [begin, end) of its cell's candidate ranges (in 1D one
/// interval of sorted order); `binned` is the number of binned particles.
inline std::size_t candidate_bounds_1d(const CellGrid& grid, std::vector<std::uint32_t>& begin,
                                       std::vector<std::uint32_t>& end) {
  const std::size_t binned = grid.cell_count() == 0 ? 0 : grid.cell(grid.cell_count() - 1).end;
  begin.resize(binned);
  end.resize(binned);
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    std::size_t lo = SIZE_MAX, hi = 0;
    for (const IndexRange& range : grid.neighbour_ranges(c))
      lo = std::min<std::size_t>(lo, range.begin), hi = std::max<std::size_t>(hi, range.end);
    const IndexRange own = grid.cell(c);
    for (ParticleIndex i = own.begin; i != own.end; ++i) {
      begin[i] = static_cast<std::uint32_t>(lo);
      end[i] = static_cast<std::uint32_t>(hi);
    }
  }
  return binned;
}

/// Lane mask "lo <= j0 + lane < hi" (j0 may be negative).
inline real_batch_bool lanes_in(std::ptrdiff_t j0, std::ptrdiff_t lo, std::ptrdiff_t hi) noexcept {
  const real_batch j = lane_indices() + real_batch(static_cast<real>(j0));
  return j >= real_batch(static_cast<real>(lo)) && j < real_batch(static_cast<real>(hi));
}

/// The batch p[j0 + lane]; lanes outside [0, size) read p[0] or p[size - 1] (the caller masks
/// them off). `padded` is how far a plain load may read.
inline real_batch load_shifted(const real* p, std::ptrdiff_t j0, std::size_t size, std::size_t padded) noexcept {
  if (j0 >= 0 && static_cast<std::size_t>(j0) + real_batch::size <= padded) return real_batch::load_unaligned(p + j0);
  alignas(64) real lanes[real_batch::size];
  for (std::size_t k = 0; k < real_batch::size; ++k) {
    const std::ptrdiff_t j = std::clamp<std::ptrdiff_t>(j0 + static_cast<std::ptrdiff_t>(k), 0,
                                                       static_cast<std::ptrdiff_t>(size) - 1);
    lanes[k] = p[j];
  }
  return real_batch::load_aligned(lanes);
}

/// Runs block_body(i0, count, k_lo, k_hi) in parallel for every block of batch_width
/// consecutive binned particles i0 ... i0 + count - 1, where [k_lo, k_hi] are the offsets
/// j - i that cover every lane's candidate bounds (candidate_bounds_1d).
template <class BlockBody>
inline void parallel_for_blocks_1d(std::size_t binned, const std::uint32_t* begin, const std::uint32_t* end,
                                   BlockBody&& block_body, std::size_t grain = 4) {
  constexpr std::size_t width = real_batch::size;
  const std::size_t blocks = (binned + width - 1) / width;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, grain), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      const std::size_t i0 = b * width, count = std::min(width, binned - i0);
      std::ptrdiff_t k_lo = PTRDIFF_MAX, k_hi = PTRDIFF_MIN;
      for (std::size_t l = 0; l < count; ++l) {
        const auto i = static_cast<std::ptrdiff_t>(i0 + l);
        k_lo = std::min(k_lo, static_cast<std::ptrdiff_t>(begin[i0 + l]) - i);
        k_hi = std::max(k_hi, static_cast<std::ptrdiff_t>(end[i0 + l]) - 1 - i);
      }
      block_body(i0, count, k_lo, k_hi);
    }
  });
}

/// Within a block (i0, count, k_lo, k_hi), calls pair(j0, lanes) for every offset k with
/// j0 = i0 + k where some lane i has j = i + k inside the store and within `support` x
/// max(h_i, h_j) of it; `lanes` marks those lanes (every pair term is a kernel of h_i, h_j
/// or their mean, zero beyond that). The pair body loads its j values with load_shifted.
template <class PairBody>
inline void for_each_offset_within_1d(std::size_t i0, std::size_t count, std::ptrdiff_t k_lo, std::ptrdiff_t k_hi,
                                      std::size_t size, std::size_t padded, const real* x, const real* h,
                                      real support, PairBody&& pair) {
  using T = real_batch;
  const T reach_factor(support * (1 + 1e-12));  // a hair wide, as kernel_reach
  const auto base = static_cast<std::ptrdiff_t>(i0);
  const T xi = T::load_unaligned(x + i0), hi = T::load_unaligned(h + i0);
  const auto own = lanes_in(0, 0, static_cast<std::ptrdiff_t>(count));
  for (std::ptrdiff_t k = k_lo; k <= k_hi; ++k) {
    const std::ptrdiff_t j0 = base + k;
    const auto inside = own && lanes_in(j0, 0, static_cast<std::ptrdiff_t>(size));
    const T xj = load_shifted(x, j0, size, padded), hj = load_shifted(h, j0, size, padded);
    const auto lanes = inside && xsimd::abs(xi - xj) < reach_factor * xsimd::max(hi, hj);
    if (xsimd::any(lanes)) pair(j0, lanes);
  }
}

}  // namespace sphswe

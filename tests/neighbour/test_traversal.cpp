// neighbour/traversal.hpp: for_each_candidate_within_2d skips only candidate batches with no
// lane within its pair's support, so a kernel sum over it equals the full traversal's bit for
// bit (scalar and SIMD), while it visits fewer batches; with a support short of the kernel's it
// loses pairs (the check can fail). In 1D, for_each_offset_within_1d pairs a block of
// consecutive particles (the lanes) with j = i + k offset by offset: the full traversal's sums
// in about one batch a particle.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <random>

#include "sphswe/neighbour/neighbour_search.hpp"
#include "sphswe/neighbour/traversal.hpp"
#include "sphswe/sph/wendland_kernel.hpp"
#include "support/point_store.hpp"

using namespace sphswe;

namespace {

using Kernel = WendlandC2<2>;

/// A jittered 40 x 40 lattice, spacing 1, h = 1.3 (about 21 pairs a particle, as in a run),
/// but h up to 2.6 in the columns x >= 30 (a deeper or stretched patch that sizes the cells).
struct Lattice : testing::PointStore {
  Lattice() : PointStore(2) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<real> jitter(-0.2, 0.2);
    store.append(1600);
    for (std::size_t k = 0; k < 1600; ++k) {
      const std::size_t column = k % 40;
      store.data(x)[k] = static_cast<real>(column) + jitter(rng);
      store.data(y)[k] = static_cast<real>(k / 40) + jitter(rng);
      store.data(h)[k] = column >= 30 ? 1.3 + 0.13 * static_cast<real>(column - 30) : 1.3;
    }
  }
};

/// Sum over i of sum_j W(r_ij, (h_i + h_j) / 2), and the number of batches the pair body saw
/// (support 0: the full traversal).
template <class T>
std::pair<std::vector<real>, std::size_t> kernel_sums(const Lattice& s, const NeighbourSearch& search, real support) {
  const real *x = s.store.data(s.x), *y = s.store.data(s.y), *h = s.store.data(s.h);
  std::vector<real> sums(s.store.size(), 0);
  std::size_t batches = 0;
  const CellGrid& grid = search.grid();
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    const IndexRange own = grid.cell(c);
    for (ParticleIndex i = own.begin; i != own.end; ++i) {
      T acc(0);
      const auto body = [&](std::size_t j, const auto& lanes) {
        ++batches;
        const T rx = T(x[i]) - load_at<T>(x, j), ry = T(y[i]) - load_at<T>(y, j);
        const T w = Kernel::value(xsimd::sqrt(rx * rx + ry * ry), T(2) / (T(h[i]) + load_at<T>(h, j)));
        if constexpr (std::is_same_v<T, real>) acc += lanes ? w : real(0);
        else acc += xsimd::select(lanes, w, T(0));
      };
      if (support > 0)
        for_each_candidate_within_2d<T>(grid.neighbour_ranges(c), x, y, h, x[i], y[i], h[i], support, body);
      else for_each_candidate<T>(grid.neighbour_ranges(c), body);
      if constexpr (std::is_same_v<T, real>) sums[i] = acc;
      else sums[i] = horizontal_sum(acc);
    }
  }
  return {sums, batches};
}

template <class T>
void check_within(const char* what) {
  Lattice s;
  NeighbourSearch search(2, SortPolicy{});
  search.update(s.store, s.x, s.y, s.h, 0, 2.6);
  const auto [full, all_batches] = kernel_sums<T>(s, search, 0);
  const real support = Kernel::support;
  const auto [within, near_batches] = kernel_sums<T>(s, search, support);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < full.size(); ++i) differ += full[i] != within[i];
  std::printf("traversal within the support (%s): %zu of %zu batches visited, %zu of %zu sums differ\n", what,
              near_batches, all_batches, differ, full.size());
  CHECK(differ == 0);
  CHECK(near_batches < all_batches);
  // A reach short of the support drops pairs: the sums change (the check above can fail).
  const auto [short_sums, short_batches] = kernel_sums<T>(s, search, 0.6 * support);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < full.size(); ++i) changed += full[i] != short_sums[i];
  CHECK(changed > 0);
}

}  // namespace

TEST_CASE("for_each_candidate_within_2d: the same sums as the full traversal, fewer batches") {
  check_within<real>("scalar");
  check_within<real_batch>("SIMD");
}

namespace {

/// A jittered 1D row, spacing 1, h = 1.3 except a stretched stretch (h up to 3.5) that sizes
/// the cells for everyone, as a rarefaction does in a reach.
struct Row : testing::PointStore {
  Row() : PointStore(1) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<real> jitter(-0.2, 0.2);
    store.append(400);
    for (std::size_t k = 0; k < 400; ++k) {
      store.data(x)[k] = static_cast<real>(k) + jitter(rng);
      store.data(y)[k] = 0;
      store.data(h)[k] = k >= 200 && k < 220 ? 1.3 + 0.1 * static_cast<real>(k - 200) : 1.3;
    }
  }
};

using Kernel1 = WendlandC2<1>;

/// Sum over j of W(r_ij, (h_i + h_j) / 2) per i over every candidate, and the candidates (T = real) or batches seen.
template <class T>
std::pair<std::vector<real>, std::size_t> row_sums(const Row& s, const NeighbourSearch& search) {
  const real *x = s.store.data(s.x), *h = s.store.data(s.h);
  std::vector<real> sums(s.store.size(), 0);
  std::size_t batches = 0;
  const CellGrid& grid = search.grid();
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    const IndexRange own = grid.cell(c);
    for (ParticleIndex i = own.begin; i != own.end; ++i) {
      T acc(0);
      const auto body = [&](std::size_t j, const auto& lanes) {
        ++batches;
        const T w = Kernel1::value(xsimd::abs(T(x[i]) - load_at<T>(x, j)), T(2) / (T(h[i]) + load_at<T>(h, j)));
        if constexpr (std::is_same_v<T, real>) acc += lanes ? w : real(0);
        else acc += xsimd::select(lanes, w, T(0));
      };
      for_each_candidate<T>(grid.neighbour_ranges(c), body);
      if constexpr (std::is_same_v<T, real>) sums[i] = acc;
      else sums[i] = horizontal_sum(acc);
    }
  }
  return {sums, batches};
}

}  // namespace

namespace {

/// The same row's sums with lanes over consecutive particles (parallel_for_blocks_1d and
/// for_each_offset_within_1d), and the offsets visited.
std::pair<std::vector<real>, std::size_t> row_sums_by_block(const Row& s, const NeighbourSearch& search, real support) {
  const real *x = s.store.data(s.x), *h = s.store.data(s.h);
  std::vector<std::uint32_t> begin, end;
  const std::size_t binned = candidate_bounds_1d(search.grid(), begin, end);
  std::vector<real> sums(binned, 0);
  std::atomic<std::size_t> offsets{0};
  parallel_for_blocks_1d(binned, begin.data(), end.data(),
                         [&](std::size_t i0, std::size_t count, std::ptrdiff_t k_lo, std::ptrdiff_t k_hi) {
    using T = real_batch;
    T acc(0);
    const T xi = T::load_unaligned(x + i0), hi = T::load_unaligned(h + i0);
    for_each_offset_within_1d(i0, count, k_lo, k_hi, binned, s.store.padded_size(), x, h, support,
                              [&](std::ptrdiff_t j0, const auto& lanes) {
      ++offsets;
      const T xj = load_shifted(x, j0, binned, s.store.padded_size()), hj = load_shifted(h, j0, binned, s.store.padded_size());
      acc += xsimd::select(lanes, Kernel1::value(xsimd::abs(xi - xj), T(2) / (hi + hj)), T(0));
    });
    alignas(64) real lanes[simd_width];
    acc.store_aligned(lanes);
    for (std::size_t k = 0; k < count; ++k) sums[i0 + k] = lanes[k];
  });
  return {sums, offsets.load()};
}

}  // namespace

TEST_CASE("for_each_offset_within_1d: lanes over consecutive particles get the full traversal's sums") {
  Row s;
  NeighbourSearch search(1, SortPolicy{});
  search.update(s.store, s.x, s.x, s.h, 0, 3.2);
  const auto [full, all_batches] = row_sums<real>(s, search);
  const auto [blocked, offsets] = row_sums_by_block(s, search, Kernel1::support);
  REQUIRE(blocked.size() == full.size());
  real worst = 0;
  for (std::size_t i = 0; i < full.size(); ++i) worst = std::max(worst, std::abs(blocked[i] - full[i]) / full[i]);
  const double per_particle = static_cast<double>(offsets) / static_cast<double>(full.size());
  std::printf("1D traversal by blocks of %zu particles: %.2f batches a particle (the scalar traversal: %.2f "
              "candidates), largest relative difference %.2e\n",
              simd_width, per_particle, static_cast<double>(all_batches) / static_cast<double>(full.size()), worst);
  CHECK(worst <= 1e-14);
  // About one batch a particle: the lanes share their offsets (with 8 lanes and about 7 neighbours).
  CHECK(per_particle < 1.5);
  // A reach short of the support drops pairs (the check above can fail).
  const auto [short_sums, short_offsets] = row_sums_by_block(s, search, 0.6 * Kernel1::support);
  real lost = 0;
  for (std::size_t i = 0; i < full.size(); ++i) lost = std::max(lost, std::abs(short_sums[i] - full[i]) / full[i]);
  CHECK(lost > 1e-3);
}

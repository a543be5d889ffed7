// The neighbour search finds exactly the brute-force neighbour set (r < 2 max(h_i, h_j),
// variable h) in 1D and 2D, also after particles moved without a re-sort; a shuffle followed
// by a re-sort gives the same kernel sums (per particle id) to 1e-12 relative.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include "sphswe/neighbour/neighbour_search.hpp"
#include "sphswe/neighbour/traversal.hpp"
#include "sphswe/sph/kernel_sum.hpp"
#include "support/point_store.hpp"

using namespace sphswe;

namespace {

using Scene = testing::PointStore;

void fill_random(Scene& s, int dim, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<real> ux(0, dim == 2 ? 30 : 400), uy(0, 20), uh(0.3, 1.0), um(0.5, 2);
  s.store.append(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.store.data(s.x)[i] = ux(rng);
    s.store.data(s.y)[i] = dim == 2 ? uy(rng) : 0;
    s.store.data(s.h)[i] = uh(rng);
    s.store.data(s.m)[i] = um(rng);
  }
}

/// Neighbour sets by id, found through the grid's candidate ranges.
std::vector<std::set<ParticleId>> grid_neighbours(const Scene& s, const NeighbourSearch& search, int dim) {
  const std::size_t n = s.store.size();
  std::vector<std::set<ParticleId>> result(n);
  const real *x = s.store.data(s.x), *y = s.store.data(s.y), *h = s.store.data(s.h);
  const auto ids = s.store.ids();
  parallel_for_particles(search.grid(), [&](ParticleIndex i, std::span<const IndexRange> candidates) {
    for_each_candidate<real>(candidates, [&](std::size_t j, bool) {
      const real dx = x[i] - x[j], dy = dim == 2 ? y[i] - y[j] : 0;
      if (std::sqrt(dx * dx + dy * dy) < 2 * std::max(h[i], h[j])) result[ids[i]].insert(ids[j]);
    });
  });
  return result;
}

std::vector<std::set<ParticleId>> brute_force_neighbours(const Scene& s, int dim) {
  const std::size_t n = s.store.size();
  std::vector<std::set<ParticleId>> result(n);
  const real *x = s.store.data(s.x), *y = s.store.data(s.y), *h = s.store.data(s.h);
  const auto ids = s.store.ids();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const real dx = x[i] - x[j], dy = dim == 2 ? y[i] - y[j] : 0;
      if (std::sqrt(dx * dx + dy * dy) < 2 * std::max(h[i], h[j])) result[ids[i]].insert(ids[j]);
    }
  return result;
}

}  // namespace

TEST_CASE("neighbour search equals brute force with variable h, before and after motion") {
  for (int dim : {1, 2}) {
    Scene s(dim);
    fill_random(s, dim, 3000, 42 + dim);
    NeighbourSearch search(dim, SortPolicy{1000, 0.3, 1.0});
    CHECK(search.update(s.store, s.x, s.y, s.h));  // first call always sorts
    auto expected = brute_force_neighbours(s, dim);
    auto found = grid_neighbours(s, search, dim);
    std::size_t pairs = 0, mismatches = 0;
    for (std::size_t k = 0; k < expected.size(); ++k) {
      pairs += expected[k].size();
      mismatches += expected[k] != found[k];
    }
    std::printf("%dD: %zu pairs, %zu particles with a different neighbour set\n", dim, pairs, mismatches);
    CHECK(mismatches == 0);

    // Move every particle by less than the skin allows: no re-sort, still exact.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<real> jitter(-1, 1);
    const real step = 0.2 * search.grid().cell_size() * 0.3 / std::sqrt(2.0);
    for (std::size_t i = 0; i < s.store.size(); ++i) {
      s.store.data(s.x)[i] += step * jitter(rng);
      if (dim == 2) s.store.data(s.y)[i] += step * jitter(rng);
    }
    const std::int64_t sorts = search.sort_count();
    search.update(s.store, s.x, s.y, s.h);
    expected = brute_force_neighbours(s, dim);
    found = grid_neighbours(s, search, dim);
    mismatches = 0;
    for (std::size_t k = 0; k < expected.size(); ++k) mismatches += expected[k] != found[k];
    CHECK(mismatches == 0);
    INFO("sorts before and after small motion: ", sorts, " ", search.sort_count());

    // A large motion forces a re-sort, and the result is still exact.
    for (std::size_t i = 0; i < s.store.size(); ++i) s.store.data(s.x)[i] += 3 * jitter(rng);
    CHECK(search.update(s.store, s.x, s.y, s.h));
    expected = brute_force_neighbours(s, dim);
    found = grid_neighbours(s, search, dim);
    mismatches = 0;
    for (std::size_t k = 0; k < expected.size(); ++k) mismatches += expected[k] != found[k];
    CHECK(mismatches == 0);
  }
}

TEST_CASE("re-sort policy: every N steps, on additions and on removals") {
  Scene s(2);
  fill_random(s, 2, 500, 9);
  NeighbourSearch search(2, SortPolicy{3, 0.2, 1.0});
  CHECK(search.update(s.store, s.x, s.y, s.h));
  CHECK_FALSE(search.update(s.store, s.x, s.y, s.h));
  CHECK_FALSE(search.update(s.store, s.x, s.y, s.h));
  CHECK(search.update(s.store, s.x, s.y, s.h));  // third call since the sort
  s.store.mark_for_removal(7);
  CHECK(search.update(s.store, s.x, s.y, s.h));
  CHECK(s.store.size() == 499);
  const std::size_t first = s.store.append(1);
  s.store.data(s.x)[first] = 1;
  s.store.data(s.y)[first] = 1;
  s.store.data(s.h)[first] = 0.5;
  CHECK(search.update(s.store, s.x, s.y, s.h));
  CHECK(s.store.size() == 500);
}

template <int Dim, class T>
std::vector<real> sums_by_id(const Scene& s, const NeighbourSearch& search) {
  std::vector<real> out(s.store.size());
  const KernelSumInputs in{s.store.data(s.x), s.store.data(s.y), s.store.data(s.m), s.store.data(s.h)};
  const auto ids = s.store.ids();
  parallel_for_particles(search.grid(), [&](ParticleIndex i, std::span<const IndexRange> c) {
    out[ids[i]] = kernel_sum<Dim, T>(i, c, in);
  });
  return out;
}

template <int Dim>
void check_sort_invariance() {
  Scene s(Dim);
  fill_random(s, Dim, 20000, 77);
  NeighbourSearch search(Dim, SortPolicy{100, 0.2, 1.0});
  search.update(s.store, s.x, s.y, s.h);
  const auto before = sums_by_id<Dim, real>(s, search);
  const auto simd = sums_by_id<Dim, real_batch>(s, search);

  std::vector<ParticleIndex> shuffle(s.store.size());
  for (ParticleIndex k = 0; k < shuffle.size(); ++k) shuffle[k] = k;
  std::mt19937 rng(123);
  std::shuffle(shuffle.begin(), shuffle.end(), rng);
  s.store.apply_permutation(shuffle);
  CHECK(search.update(s.store, s.x, s.y, s.h));  // the store was reordered: must re-sort
  const auto after = sums_by_id<Dim, real>(s, search);

  real worst_resort = 0, worst_simd = 0;
  for (std::size_t k = 0; k < before.size(); ++k) {
    worst_resort = std::max(worst_resort, std::abs(after[k] - before[k]) / std::abs(before[k]));
    worst_simd = std::max(worst_simd, std::abs(simd[k] - before[k]) / std::abs(before[k]));
  }
  std::printf("%dD kernel sums: shuffle + re-sort max rel. change %.2e; SIMD (%s) vs scalar %.2e\n", Dim,
              worst_resort, simd_arch_name(), worst_simd);
  CHECK(worst_resort <= 1e-12);
  CHECK(worst_simd <= 1e-12);
}

TEST_CASE("sorting invariance of neighbour sums, scalar and SIMD") {
  check_sort_invariance<1>();
  check_sort_invariance<2>();
}

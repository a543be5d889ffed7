// neighbour/traversal.hpp: for_each_candidate_within skips only candidate batches with no lane
// within reach, so a kernel sum over it equals the full traversal's bit for bit (scalar and
// SIMD), while it visits fewer batches; with a reach below the support it loses pairs (the
// check can fail).
#include <doctest/doctest.h>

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

/// A jittered 40 x 40 lattice, spacing 1, h = 1.3 (about 21 pairs a particle, as in a run).
struct Lattice : testing::PointStore {
  Lattice() : PointStore(2) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<real> jitter(-0.2, 0.2);
    store.append(1600);
    for (std::size_t k = 0; k < 1600; ++k) {
      store.data(x)[k] = static_cast<real>(k % 40) + jitter(rng);
      store.data(y)[k] = static_cast<real>(k / 40) + jitter(rng);
      store.data(h)[k] = 1.3;
    }
  }
};

/// Sum over i of sum_j W(r_ij, h_i), and the number of batches the pair body saw.
template <class T>
std::pair<std::vector<real>, std::size_t> kernel_sums(const Lattice& s, const NeighbourSearch& search, real reach) {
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
        const T w = Kernel::value(xsimd::sqrt(rx * rx + ry * ry), T(1 / h[i]));
        if constexpr (std::is_same_v<T, real>) acc += lanes ? w : real(0);
        else acc += xsimd::select(lanes, w, T(0));
      };
      if (reach > 0) for_each_candidate_within<T>(grid.neighbour_ranges(c), x, y, x[i], y[i], reach, body);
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
  search.update(s.store, s.x, s.y, s.h, 0, 1.3);
  const auto [full, all_batches] = kernel_sums<T>(s, search, 0);
  const real support = Kernel::support * 1.3 * (1 + 1e-12);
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

TEST_CASE("for_each_candidate_within: the same sums as the full traversal, fewer batches") {
  check_within<real>("scalar");
  check_within<real_batch>("SIMD");
}

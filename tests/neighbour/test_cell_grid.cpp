// Binning invariants: every particle in exactly one cell, cell keys strictly increasing,
// each particle inside its cell, neighbour ranges sorted, disjoint and covering the 3x3 cells.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include "sphswe/neighbour/cell_grid.hpp"

using namespace sphswe;

TEST_CASE("cell grid binning invariants in 1D and 2D") {
  for (int dim : {1, 2}) {
    std::mt19937_64 rng(11 + dim);
    std::uniform_real_distribution<real> ux(-50, 150), uy(3, 40);
    const std::size_t n = 20000;
    std::vector<real> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = ux(rng);
      y[i] = uy(rng);
    }
    std::vector<std::uint8_t> removed(n, 0);
    for (std::size_t i = 0; i < n; i += 97) removed[i] = 1;
    const std::size_t kept = n - std::count(removed.begin(), removed.end(), 1);

    CellGrid grid;
    const real cell = 1.7;
    grid.bin(dim, x.data(), y.data(), n, cell, removed.data());
    const auto perm = grid.permutation();
    REQUIRE(perm.size() == kept);
    std::vector<int> seen(n, 0);
    for (ParticleIndex old : perm) {
      REQUIRE(old < n);
      ++seen[old];
    }
    for (std::size_t i = 0; i < n; ++i) CHECK(seen[i] == (removed[i] ? 0 : 1));

    // Cells tile [0, kept) in order, keys strictly increase, members lie in their cell.
    ParticleIndex expected_begin = 0;
    for (std::size_t c = 0; c < grid.cell_count(); ++c) {
      const IndexRange r = grid.cell(c);
      CHECK(r.begin == expected_begin);
      CHECK(r.end > r.begin);
      expected_begin = r.end;
      if (c > 0) CHECK(grid.cell_key(c) > grid.cell_key(c - 1));
      for (ParticleIndex k = r.begin; k < r.end; ++k)
        CHECK(grid.key_of_point(x[perm[k]], y[perm[k]]) == grid.cell_key(c));
      const auto ranges = grid.neighbour_ranges(c);
      std::size_t covered = 0;
      for (std::size_t q = 0; q < ranges.size(); ++q) {
        CHECK(ranges[q].end > ranges[q].begin);
        if (q > 0) CHECK(ranges[q].begin > ranges[q - 1].end);  // sorted, disjoint, merged
        covered += ranges[q].size();
      }
      // Coverage: the ranges hold exactly the particles of the 3 or 3x3 neighbouring cells.
      std::int64_t cx, cy;
      grid.cell_coordinates(x[perm[r.begin]], y[perm[r.begin]], cx, cy);
      std::size_t expected = 0;
      for (int dy = (dim == 2 ? -1 : 0); dy <= (dim == 2 ? 1 : 0); ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::size_t nc = grid.find_cell(grid.key_of_cell(cx + dx, cy + dy));
          if (nc < grid.cell_count()) expected += grid.cell(nc).size();
        }
      CHECK(covered == expected);
    }
    CHECK(expected_begin == kept);
    std::printf("%dD: %zu particles in %zu cells, %.2f contiguous neighbour ranges per cell\n", dim, kept,
                grid.cell_count(), grid.mean_ranges_per_cell());
    if (dim == 1) CHECK(grid.mean_ranges_per_cell() == doctest::Approx(1.0));
    else CHECK(grid.mean_ranges_per_cell() < 9.0);
  }
}

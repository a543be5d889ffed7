// geometry::PowerCell: Voronoi and power cells of lattices, walls, edges of the water.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "sphswe/geometry/power_cell.hpp"

using sphswe::real;
using sphswe::geometry::PowerCell;

namespace {

/// The cell of the particle at the origin of a lattice a x b (rows offset by `shift` x a),
/// neighbours within `reach`, all of weight w.
PowerCell lattice_cell(real a, real b, real shift, real reach, real w = 0) {
  PowerCell cell(reach);
  for (int row = -6; row <= 6; ++row)
    for (int col = -12; col <= 12; ++col) {
      const real dx = (col + shift * (row % 2 != 0)) * a, dy = row * b;
      if ((dx != 0 || dy != 0) && dx * dx + dy * dy < reach * reach) cell.cut_by_neighbour(dx, dy, w, w);
    }
  return cell;
}

}  // namespace

TEST_CASE("a lattice particle's cell is its own share of the plane") {
  // Square, stretched (the dam break's families: 2.5 x 1 and 0.25 x 1) and staggered lattices.
  struct Lattice {
    real a, b, shift, reach;
  } lattices[] = {{1, 1, 0, 2.6}, {2.5, 1, 0, 4.1}, {0.25, 1, 0, 2.1}, {1, 0.866, 0.5, 2.6}, {0.5, 0.45, 0.5, 1.3}};
  for (const auto& l : lattices) {
    const PowerCell cell = lattice_cell(l.a, l.b, l.shift, l.reach);
    MESSAGE("lattice " << l.a << " x " << l.b << " (shift " << l.shift << "): cell " << cell.area() << " m^2");
    CHECK(cell.closed());
    CHECK(cell.area() == doctest::Approx(l.a * l.b).epsilon(1e-12));
  }
}

TEST_CASE("equal weights give the Voronoi cell; a heavier neighbour takes more of the plane") {
  // Two particles 1 m apart inside a box of four far ones: the boundary between them sits at
  // (1 + w_i - w_j) / 2 from the first.
  for (const real dw : {0.0, 0.2, -0.3}) {
    PowerCell cell(4);
    cell.cut_by_neighbour(1, 0, dw, 0);
    for (const auto& [dx, dy] : {std::pair{-1.0, 0.0}, {0.0, 1.0}, {0.0, -1.0}}) cell.cut_by_neighbour(dx, dy, 0, 0);
    // x from -0.5 to (1 + dw) / 2, y from -0.5 to 0.5.
    CHECK(cell.area() == doctest::Approx(0.5 + 0.5 * (1 + dw)).epsilon(1e-12));
  }
}

TEST_CASE("a wall closes the cell along its line") {
  // A row of particles along a wall 0.3 m below them: cells 1 m wide from the wall to the
  // bisector with the next row up (1 m above: 0.5 m).
  PowerCell cell(2.6);
  cell.cut_by_wall(0, -0.3, 0, 1);
  for (int col = -3; col <= 3; ++col)
    for (int row = 0; row <= 2; ++row)
      if (col != 0 || row != 0) cell.cut_by_neighbour(col, row, 0, 0);
  CHECK(cell.closed());
  CHECK(cell.area() == doctest::Approx(0.8).epsilon(1e-12));
}

TEST_CASE("a particle at an edge of the water has no closed cell") {
  // Neighbours on one side only: the cell runs out to the square.
  PowerCell cell(2);
  for (int col = -2; col <= 2; ++col)
    for (int row = -2; row <= 0; ++row)
      if (col != 0 || row != 0) cell.cut_by_neighbour(col * 0.8, row * 0.8, 0, 0);
  CHECK_FALSE(cell.closed());
  // A neighbour that sits where the particle is (no boundary) and one whose power cell swallows
  // the particle's leave nothing.
  PowerCell swallowed(2);
  swallowed.cut_by_neighbour(0.1, 0, 0, 1);
  swallowed.cut_by_neighbour(-0.1, 0, 0, 1);
  CHECK(swallowed.empty());
  CHECK(swallowed.area() == 0);
}

TEST_CASE("the power weight of a particle's own area splits a 10 : 1 contact about by area") {
  // Columns of large particles (2.5 x 1, V = 2.5) for x < 0 and small ones (0.25 x 1) for x > 0,
  // the contact between the last large column at x = -1.25 and the first small one at x = 0.125.
  // Voronoi gives the small particle half the gap; the power cell with w = V / pi gives it less,
  // nearer its own quarter of a square metre.
  const real big = 2.5 / std::numbers::pi, small = 0.25 / std::numbers::pi;
  auto small_cell = [&](bool power) {
    PowerCell cell(1.3);
    for (int row = -2; row <= 2; ++row) {
      for (int col = -1; col >= -3; --col) cell.cut_by_neighbour(-1.375 + (col + 1) * 2.5, row, power ? small : 0, power ? big : 0);
      for (int col = 0; col <= 5; ++col)
        if (col != 0 || row != 0) cell.cut_by_neighbour(col * 0.25, row, power ? small : 0, power ? small : 0);
    }
    return cell;
  };
  const real voronoi = small_cell(false).area(), power = small_cell(true).area();
  MESSAGE("small particle at the contact: Voronoi cell " << voronoi << " m^2, power cell " << power << " m^2 (own area 0.25)");
  CHECK(voronoi > 0.6);
  CHECK(std::abs(power - 0.25) < std::abs(voronoi - 0.25));
}

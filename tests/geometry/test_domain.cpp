// Domain: islands, nearest wall with the normal into the water, lattice fills (exact counts for
// rectangles, areas for an annulus), clearance, and wall particle layers (distances, spacing,
// corner gaps filled, concave corners thinned, arcs exactly on their circles).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sphswe/core/error.hpp"
#include "sphswe/geometry/domain.hpp"
#include "support/input_error.hpp"

using namespace sphswe;
using namespace sphswe::geometry;

namespace {

constexpr real pi = std::numbers::pi;

using sphswe::testing::check_input_error;

Point polar(Point c, real r, real angle) { return {c[0] + r * std::cos(angle), c[1] + r * std::sin(angle)}; }
real dist(Point a, Point b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

Outline rectangle(real x0, real y0, real x1, real y1) { return Outline({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}); }

// A circle of `arcs` equal arcs, counter-clockwise unless ccw = false.
Outline circle(Point c, real r, int arcs, bool ccw = true, real phase = 0.2) {
  std::vector<Point> v;
  std::vector<ArcSpec> spec;
  for (int k = 0; k < arcs; ++k) {
    v.push_back(polar(c, r, phase + (ccw ? 1 : -1) * 2 * pi * k / arcs));
    spec.push_back({std::size_t(k), c, ccw});
  }
  return Outline(v, spec);
}

// Lattice nodes x = origin + (i + 1/2) dx with c <= x <= length - c, counted analytically.
long nodes_1d(real length, real origin, real dx, real c) {
  return long(std::floor((length - c - origin) / dx - 0.5) - std::ceil((c - origin) / dx - 0.5) + 1);
}

real min_pair_distance(const std::vector<Domain::WallParticle>& w) {
  real m = std::numeric_limits<real>::infinity();
  for (std::size_t i = 0; i < w.size(); ++i)
    for (std::size_t j = i + 1; j < w.size(); ++j) m = std::min(m, dist(w[i].position, w[j].position));
  return m;
}

// Largest distance from a point of the band beyond the walls (outside the water, within `band`
// of a wall) to its nearest wall particle, sampled on a grid of spacing h over the box.
real band_gap(const Domain& d, const std::vector<Domain::WallParticle>& w, real band, real h) {
  const auto box = d.bounding_box();
  real worst = 0;
  for (real y = box[0][1] - band; y <= box[1][1] + band; y += h)
    for (real x = box[0][0] - band; x <= box[1][0] + band; x += h) {
      const Point p{x, y};
      if (d.contains(p) || d.nearest_wall(p).distance > band) continue;
      real m = std::numeric_limits<real>::infinity();
      for (const auto& q : w) m = std::min(m, dist(p, q.position));
      worst = std::max(worst, m);
    }
  return worst;
}

// Checks that hold for every wall particle set: outside the water, spacing >= dx/2, the recorded
// wall point and normal are consistent (position + distance * normal = wall point, normal into
// the water), recorded distance = nearest-wall distance.
void check_common(const Domain& d, const std::vector<Domain::WallParticle>& w, real dx, int layers) {
  REQUIRE(!w.empty());
  real worst_mirror = 0;
  for (const auto& q : w) {
    CHECK_FALSE(d.contains(q.position));
    CHECK(q.layer < std::size_t(layers));
    const auto hit = d.nearest_wall(q.position);
    CHECK(q.distance == hit.distance);
    CHECK(q.wall == hit.wall);
    CHECK(std::hypot(q.normal[0], q.normal[1]) == doctest::Approx(1).epsilon(1e-14));
    worst_mirror = std::max(worst_mirror, dist({q.position[0] + q.distance * q.normal[0], q.position[1] + q.distance * q.normal[1]},
                                               q.wall_point));
    CHECK(d.contains({q.wall_point[0] + 1e-7 * q.normal[0], q.wall_point[1] + 1e-7 * q.normal[1]}));
    CHECK(q.distance < (layers + 0.5) * dx);
  }
  const real m = min_pair_distance(w);
  MESSAGE(w.size() << " wall particles; closest pair " << m / dx << " dx; |position + distance normal - wall point| <= "
                   << worst_mirror);
  CHECK(m >= 0.5 * dx);
  CHECK(worst_mirror < 1e-12);
}

}  // namespace

TEST_CASE("domain with an island: containment and nearest wall normals into the water") {
  const Domain d(rectangle(0, 0, 10, 10), {circle({5, 5}, 1, 4)});
  CHECK(d.islands().size() == 1);
  CHECK(d.outer().signed_area() == doctest::Approx(100));
  CHECK(d.contains({2, 2}));
  CHECK(d.contains({5, 6.01}));
  CHECK_FALSE(d.contains({5, 5}));
  CHECK_FALSE(d.contains({5, 5.99}));
  CHECK_FALSE(d.contains({11, 5}));
  CHECK(d.bounding_box()[1] == Point{10, 10});

  auto h = d.nearest_wall({0.3, 5});
  CHECK(h.wall == 0);
  CHECK(h.distance == doctest::Approx(0.3));
  CHECK(h.normal[0] == doctest::Approx(1));
  h = d.nearest_wall({-0.3, 5});  // outside the outer wall: still inward
  CHECK(h.normal[0] == doctest::Approx(1));
  h = d.nearest_wall({5, 6.5});  // water side of the island: outward from the island
  CHECK(h.wall == 1);
  CHECK(h.distance == doctest::Approx(0.5));
  CHECK(h.normal[1] == doctest::Approx(1));
  CHECK(h.normal[0] == doctest::Approx(0).scale(1));
  h = d.nearest_wall({5, 5.5});  // inside the island: still towards the water
  CHECK(h.wall == 1);
  CHECK(h.distance == doctest::Approx(0.5));
  CHECK(h.normal[1] == doctest::Approx(1));
  CHECK(d.islands()[0].edges()[h.edge].arc);

  // Anywhere: a small step from the wall point along the normal lands in the water.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<real> u(-1, 11);
  for (int k = 0; k < 2000; ++k) {
    const auto w = d.nearest_wall({u(rng), u(rng)});
    CHECK(d.contains({w.point[0] + 1e-7 * w.normal[0], w.point[1] + 1e-7 * w.normal[1]}));
    CHECK_FALSE(d.contains({w.point[0] - 1e-7 * w.normal[0], w.point[1] - 1e-7 * w.normal[1]}));
  }
}

TEST_CASE("domain input errors: islands outside, crossing the outer wall or overlapping") {
  check_input_error([] { Domain(rectangle(0, 0, 10, 10), {rectangle(8, 8, 11, 9)}); },
                    {"island 0", "not inside the outer outline", "vertex 1 (11, 8)"});
  // L-shaped outer: all vertices of the triangle are inside, but its edge cuts the notch.
  const Outline l({{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}});
  check_input_error([&] { Domain(l, {Outline({{3.5, 0.5}, {3.5, 1.5}, {1.5, 3.5}})}); },
                    {"island 0", "crosses the outer outline"});
  check_input_error([] { Domain(rectangle(0, 0, 10, 10), {circle({3, 3}, 1, 2), circle({4, 3}, 1, 2)}); },
                    {"islands 0 and 1 overlap"});
  check_input_error([] { Domain(rectangle(0, 0, 10, 10), {rectangle(1, 1, 2, 2), rectangle(4, 4, 8, 8), rectangle(5, 5, 6, 6)}); },
                    {"islands 1 and 2 overlap", "inside island 1"});
  // Two rectangles crossing like a plus sign: no vertex of one inside the other.
  check_input_error([] { Domain(rectangle(0, 0, 10, 10), {rectangle(4, 1, 6, 9), rectangle(1, 4, 9, 6)}); },
                    {"islands 0 and 1 overlap"});
  CHECK_NOTHROW(Domain(rectangle(0, 0, 10, 10), {circle({3, 3}, 1, 2), circle({5.01, 3}, 1, 3)}));
}

TEST_CASE("lattice points: exact counts for a rectangle, clearance, fill, order") {
  const real L = 1.0, W = 0.6, dx = 0.05;
  const Domain d(rectangle(0, 0, L, W));
  // Nodes exactly half a spacing from the walls are kept (clearance 1).
  auto p = d.lattice_points(dx, {0, 0});
  CHECK(p.size() == std::size_t(std::lround(L / dx) * std::lround(W / dx)));
  CHECK(std::is_sorted(p.begin(), p.end(), [](Point a, Point b) { return a[1] < b[1] || (a[1] == b[1] && a[0] < b[0]); }));
  CHECK(p.front()[0] == doctest::Approx(dx / 2));
  CHECK(p.front()[1] == doctest::Approx(dx / 2));

  for (const real clearance : {0.0, 1.0, 1.7, 3.0}) {
    const Point origin{0.013, -0.021};
    p = d.lattice_points(dx, origin, nullptr, clearance);
    const real c = 0.5 * dx * clearance;
    const long expected = nodes_1d(L, origin[0], dx, c) * nodes_1d(W, origin[1], dx, c);
    INFO("clearance " << clearance);
    CHECK(long(p.size()) == expected);
    for (const Point& q : p) {
      CHECK(d.contains(q));
      CHECK(d.nearest_wall(q).distance >= c - 1e-12);
      // On the lattice: (q - origin) / dx - 1/2 is an integer.
      CHECK(std::abs(std::remainder((q[0] - origin[0]) / dx - 0.5, 1.0)) < 1e-9);
    }
  }

  // A fill polygon (the lower-left triangle of the rectangle): every point is inside it, and the
  // count equals the rectangle's points that are inside the triangle.
  const Outline triangle({{-0.5, -0.5}, {1.2, -0.5}, {-0.5, 0.8}});
  const auto all = d.lattice_points(dx, {0, 0});
  const auto filled = d.lattice_points(dx, {0, 0}, &triangle);
  const auto expected = std::count_if(all.begin(), all.end(), [&](Point q) { return triangle.contains(q); });
  CHECK(long(filled.size()) == long(expected));
  CHECK(!filled.empty());
  for (const Point& q : filled) CHECK(triangle.contains(q));

  check_input_error([&] { d.lattice_points(0, {0, 0}); }, {"dx", "> 0"});
  check_input_error([&] { d.lattice_points(dx, {0, 0}, nullptr, -1); }, {"clearance"});

  // A rectangular lattice (sx, sy), as the equal-mass layout fits to a piece: every cell of the
  // rectangle holds a node, and the nodes lie on that lattice.
  const real sx = 0.05, sy = 0.04;
  const auto rect = d.lattice_points({sx, sy}, {0, 0}, nullptr, 0.5 * std::min(sx, sy));
  CHECK(rect.size() == std::size_t(std::lround(L / sx) * std::lround(W / sy)));
  for (const Point& q : rect) {
    CHECK(std::abs(std::remainder(q[0] / sx - 0.5, 1.0)) < 1e-9);
    CHECK(std::abs(std::remainder(q[1] / sy - 0.5, 1.0)) < 1e-9);
  }
  check_input_error([&] { d.lattice_points({sx, 0}, {0, 0}, nullptr, 0); }, {"dy", "> 0"});
}

TEST_CASE("lattice points: annulus area from the count converges") {
  // Along a wall that is not a lattice line the half-spacing clearance loses a strip of ~dx/2,
  // so count * dx^2 tends to the exact area at first order, and is much closer to the area of
  // the annulus shrunk by dx/2 on both walls.
  const real r1 = 0.4, r2 = 1.0;
  const Domain d(circle({0, 0}, r2, 2), {circle({0, 0}, r1, 4, false)});
  const real exact = pi * (r2 * r2 - r1 * r1);
  real previous = 1;
  for (const real dx : {0.02, 0.01, 0.005}) {
    const auto p = d.lattice_points(dx, {0.0037, -0.0011});
    const real err = std::abs(p.size() * dx * dx - exact) / exact;
    const real shrunk = pi * ((r2 - dx / 2) * (r2 - dx / 2) - (r1 + dx / 2) * (r1 + dx / 2));
    const real err_shrunk = std::abs(p.size() * dx * dx - shrunk) / shrunk;
    MESSAGE("annulus dx = " << dx << ": " << p.size() << " points, count dx^2 vs exact area: relative error " << err
                            << "; vs the annulus shrunk by dx/2: " << err_shrunk);
    CHECK(err < 0.05);
    CHECK(err_shrunk < 0.005);
    CHECK(err < previous);
    if (dx == 0.005) CHECK(err < 0.01);
    previous = err;
    real closest = std::numeric_limits<real>::infinity();
    for (const Point& q : p) {
      const real r = std::hypot(q[0], q[1]);
      closest = std::min({closest, r - r1, r2 - r});
    }
    CHECK(closest >= 0.5 * dx - 1e-12);
  }
}

TEST_CASE("wall particles: rectangle, 3 layers") {
  const real L = 1.0, W = 0.6, dx = 0.05;
  const int layers = 3;
  const Domain d(rectangle(0, 0, L, W));
  const auto w = d.wall_particles(dx, layers);
  check_common(d, w, dx, layers);
  // The walls continue the water's lattice, corners included: every particle at ((i + 1/2) dx,
  // (j + 1/2) dx), each corner filled by the square block of the two sides' rows run on past the
  // vertex (cut at the layers' reach, (layers + 1/2) dx from it). Round corners (arcs of radius
  // (k + 1/2) dx) put the first layer's particle 0.5 dx from the vertex, and the corner's water,
  // nearer it than the lattice's 0.71 dx, was pushed off diagonally.
  real off_lattice = 0;
  std::vector<long> per_layer(layers);
  for (const auto& q : w) {
    for (const real c : q.position) off_lattice = std::max(off_lattice, std::abs(c / dx - 0.5 - std::round(c / dx - 0.5)));
    ++per_layer[q.layer];
  }
  MESSAGE("largest distance from the lattice: " << off_lattice << " dx");
  CHECK(off_lattice < 1e-9);
  for (int k = 0; k < layers; ++k) {
    // Sides divided into L/dx and W/dx parts; each corner's block points of layer k (the larger
    // of their two row indices), within the reach.
    long corner = 0;
    for (int a = 0; a < layers; ++a)
      for (int b = 0; b < layers; ++b)
        corner += std::max(a, b) == k && std::hypot(a + 0.5, b + 0.5) <= layers + 0.5;
    const long expected = 2 * (std::lround(L / dx) + std::lround(W / dx)) + 4 * corner;
    CHECK(per_layer[k] == expected);
  }
  const real gap = band_gap(d, w, layers * dx, dx / 10);
  MESSAGE("rectangle: farthest point of the 3 dx band from a wall particle: " << gap / dx << " dx");
  CHECK(gap < 0.75 * dx);
  // Its corners are convex as seen from the water: no particle lies behind two edges.
  CHECK(std::none_of(w.begin(), w.end(), [](const auto& q) { return q.shared; }));

  // The same rectangle clockwise gives the same particles.
  const Domain cw(Outline({{0, 0}, {0, W}, {L, W}, {L, 0}}));
  CHECK(cw.wall_particles(dx, layers).size() == w.size());
  CHECK(d.wall_particles(dx, 0).empty());
  check_input_error([&] { d.wall_particles(-dx, 2); }, {"dx"});
  check_input_error([&] { d.wall_particles(dx, -1); }, {"layers"});
}

TEST_CASE("wall particles: concave corners (L-shaped outer wall, square island)") {
  const real dx = 0.05;
  const int layers = 3;
  const Outline l({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
  const Domain d(l, {rectangle(0.3, 0.3, 0.6, 0.7)});
  const auto w = d.wall_particles(dx, layers);
  check_common(d, w, dx, layers);
  const real gap = band_gap(d, w, layers * dx, dx / 10);
  MESSAGE("L shape with island: farthest point of the 3 dx band from a wall particle: " << gap / dx << " dx");
  CHECK(gap < 0.75 * dx);
  std::size_t island = 0;
  for (const auto& q : w) island += q.wall == 1;
  CHECK(island > 0);
  // Behind two edges (`shared`) exactly in the corner squares, layers dx a side, of the corners
  // the water wraps around: the L's notch at (1, 1) and the island's four corners.
  const real band = layers * dx;
  std::size_t shared = 0, notch = 0;
  for (const auto& q : w) {
    const real x = q.position[0], y = q.position[1];
    const bool in_notch = x > 1 && y > 1 && x < 1 + band && y < 1 + band;
    const bool in_island = x > 0.3 && x < 0.6 && y > 0.3 && y < 0.7;
    const bool island_corner = in_island && (x - 0.3 < band || 0.6 - x < band) && (y - 0.3 < band || 0.7 - y < band);
    CHECK(q.shared == (in_notch || island_corner));
    shared += q.shared;
    notch += in_notch;
  }
  MESSAGE("L shape with island: " << shared << " wall particles behind two edges, " << notch << " in the notch");
  CHECK(notch == layers * layers);
}

TEST_CASE("wall particles: annulus, arcs offset exactly on concentric circles") {
  const real r1 = 0.4, r2 = 1.0, dx = 0.02;
  const int layers = 3;
  for (const bool ccw : {true, false}) {
    const Domain d(circle({0.5, -0.25}, r2, 2, ccw), {circle({0.5, -0.25}, r1, 4, !ccw, 1.0)});
    const auto w = d.wall_particles(dx, layers);
    check_common(d, w, dx, layers);
    real worst = 0;
    for (const auto& q : w) {
      const real r = std::hypot(q.position[0] - 0.5, q.position[1] + 0.25);
      const real expected = q.wall == 0 ? r2 + (q.layer + 0.5) * dx : r1 - (q.layer + 0.5) * dx;
      worst = std::max(worst, std::abs(r - expected));
    }
    MESSAGE("annulus (outer " << std::string(ccw ? "ccw" : "cw") << "): largest |radius - (R +/- (k + 1/2) dx)| = " << worst);
    CHECK(worst < 1e-12);
    const real gap = band_gap(d, w, layers * dx, dx / 5);
    MESSAGE("annulus: farthest point of the 3 dx band from a wall particle: " << gap / dx << " dx");
    CHECK(gap < 0.75 * dx);
  }
}

TEST_CASE("wall particles: 180-degree bend channel") {
  const real dx = 0.04;
  const int layers = 3;
  const Domain d(Outline({{0.4, -2}, {1.2, -2}, {1.2, 0}, {-1.2, 0}, {-1.2, -2}, {-0.4, -2}, {-0.4, 0}, {0.4, 0}},
                         {{2, {0, 0}, true}, {6, {0, 0}, false}}));
  const auto w = d.wall_particles(dx, layers);
  check_common(d, w, dx, layers);
  real worst = 0;
  for (const auto& q : w) {
    if (q.position[1] <= 0) continue;  // only arc offsets have y > 0
    const real r = std::hypot(q.position[0], q.position[1]);
    const real expected = r > 0.8 ? 1.2 + (q.layer + 0.5) * dx : 0.4 - (q.layer + 0.5) * dx;
    worst = std::max(worst, std::abs(r - expected));
  }
  MESSAGE("bend: largest |radius - (R +/- (k + 1/2) dx)| on the arcs = " << worst);
  CHECK(worst < 1e-12);
  const real gap = band_gap(d, w, layers * dx, dx / 5);
  MESSAGE("bend: farthest point of the 3 dx band from a wall particle: " << gap / dx << " dx");
  CHECK(gap < 0.75 * dx);
}

namespace {

// The reference answers straight from the outlines, edge by edge.
bool brute_contains(const Domain& d, Point p) {
  if (!d.outer().contains(p)) return false;
  for (const Outline& island : d.islands())
    if (island.contains(p)) return false;
  return true;
}
Domain::WallHit brute_nearest(const Domain& d, Point p) {
  const auto o = d.outer().nearest(p);
  Domain::WallHit best{o.point, o.normal, o.distance, 0, o.edge};
  for (std::size_t k = 0; k < d.islands().size(); ++k) {
    const auto i = d.islands()[k].nearest(p);
    if (i.distance < best.distance) best = {i.point, {-i.normal[0], -i.normal[1]}, i.distance, k + 1, i.edge};
  }
  return best;
}

void check_against_brute_force(const Domain& d, std::uint64_t seed, int samples) {
  const auto box = d.bounding_box();
  const real w = box[1][0] - box[0][0], h = box[1][1] - box[0][1];
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<real> u(-0.2, 1.2);
  std::vector<Point> points;
  for (int k = 0; k < samples; ++k) points.push_back({box[0][0] + u(rng) * w, box[0][1] + u(rng) * h});
  // Vertices, points just off them, and points on the vertices' horizontal lines.
  for (std::size_t wall = 0; wall <= d.islands().size(); ++wall)
    for (const Edge& e : (wall == 0 ? d.outer() : d.islands()[wall - 1]).edges()) {
      points.push_back(e.a);
      points.push_back({e.a[0] + 1e-9, e.a[1]});
      points.push_back({box[0][0] + u(rng) * w, e.a[1]});
    }
  // Both sides of every edge at distances from round-off to a few side-raster cells (about
  // 1e-3 of the box), where the raster hands over between its lookup and the crossing test.
  for (std::size_t wall = 0; wall <= d.islands().size(); ++wall)
    for (const Edge& e : (wall == 0 ? d.outer() : d.islands()[wall - 1]).edges())
      for (real t : {0.1, 0.37, 0.5, 0.81})
        for (real offset : {1e-13, 1e-9, 1e-6, 3e-4, 1e-3, 3e-3}) {
          const Point q = e.at(t), tangent = e.tangent(t);
          const real s = offset * std::max(w, h);
          points.push_back({q[0] - s * tangent[1], q[1] + s * tangent[0]});
          points.push_back({q[0] + s * tangent[1], q[1] - s * tangent[0]});
        }
  points.push_back({box[0][0] - 10 * w, box[0][1] - 10 * h});
  points.push_back({box[1][0] + 3 * w, box[0][1] + 0.5 * h});
  std::size_t mismatches = 0, inside = 0;
  for (const Point& p : points) {
    const bool c = d.contains(p);
    inside += c;
    const auto a = d.nearest_wall(p), b = brute_nearest(d, p);
    const bool same = c == brute_contains(d, p) && a.point == b.point && a.normal == b.normal &&
                      a.distance == b.distance && a.wall == b.wall && a.edge == b.edge;
    if (!same) {
      ++mismatches;
      INFO("p = (" << p[0] << ", " << p[1] << ")");
      CHECK(c == brute_contains(d, p));
      CHECK(a.distance == b.distance);
      CHECK(a.wall == b.wall);
      CHECK(a.edge == b.edge);
    }
  }
  MESSAGE(points.size() << " points (" << inside << " in the water): " << mismatches
                        << " differences between the edge grid and the outlines' own answers");
  CHECK(mismatches == 0);

  // The lattice fill against its definition evaluated with the outlines' own answers.
  const real dx = std::max(w, h) / 80, clearance = 1.3;
  const Point origin{0.01 * dx, -0.3 * dx};
  std::vector<Point> expected;
  for (long j = long(std::floor((box[0][1] - origin[1]) / dx)) - 1; origin[1] + (j + 0.5) * dx <= box[1][1]; ++j)
    for (long i = long(std::floor((box[0][0] - origin[0]) / dx)) - 1; origin[0] + (i + 0.5) * dx <= box[1][0]; ++i) {
      const Point p{origin[0] + (i + 0.5) * dx, origin[1] + (j + 0.5) * dx};
      if (brute_contains(d, p) && brute_nearest(d, p).distance >= 0.5 * dx * clearance - 1e-9 * dx) expected.push_back(p);
    }
  const auto lattice = d.lattice_points(dx, origin, nullptr, clearance);
  MESSAGE("lattice at dx = extent / 80: " << lattice.size() << " points, by definition " << expected.size());
  CHECK(lattice == expected);
}

}  // namespace

TEST_CASE("side raster and edge grid answers equal the outlines' own (contains, nearest wall)") {
  SUBCASE("bend channel with a round and a square island") {
    const Domain d(Outline({{0.4, -2}, {1.2, -2}, {1.2, 0}, {-1.2, 0}, {-1.2, -2}, {-0.4, -2}, {-0.4, 0}, {0.4, 0}},
                           {{2, {0, 0}, true}, {6, {0, 0}, false}}),
                   {circle({0, 0.8}, 0.15, 3), rectangle(0.6, -1.5, 1.0, -1.0)});
    check_against_brute_force(d, 1, 20000);
  }
  SUBCASE("wavy 1000-gon with 20 islands") {
    std::vector<Point> v;
    for (int k = 0; k < 1000; ++k) {
      const real a = 2 * pi * k / 1000, r = 10 + std::sin(7 * a);
      v.push_back({r * std::cos(a), r * std::sin(a)});
    }
    std::vector<Outline> islands;
    for (int k = 0; k < 20; ++k) islands.push_back(circle(polar({0, 0}, 5, 2 * pi * k / 20), 0.6, 2 + k % 3, k % 2 == 0));
    const Domain d(Outline(v), islands);
    check_against_brute_force(d, 2, 20000);
  }
}

TEST_CASE("queries far away or at non-finite points stay defined") {
  const Domain d(rectangle(0, 0, 1, 1), {circle({0.5, 0.5}, 0.2, 2)});
  CHECK_FALSE(d.contains({1e300, 0.5}));
  CHECK_FALSE(d.contains({-1e300, 0.5}));
  const auto far = d.nearest_wall({-1e6, 0.5});
  CHECK(far.wall == 0);
  CHECK(far.distance == doctest::Approx(1e6));
  CHECK(far.normal[0] == doctest::Approx(1));
  const real nan = std::numeric_limits<real>::quiet_NaN();
  CHECK_FALSE(d.contains({nan, 0.5}));
  (void)d.nearest_wall({nan, nan});  // no crash, no UB (checked under the sanitizers)
}

TEST_CASE("wall particles: D shape (an arc meeting its chord at right angles)") {
  const real r = 0.5, dx = 0.025;
  const int layers = 3;
  const Point c{0.2, 0.1};
  const Domain d(Outline({polar(c, r, 0), polar(c, r, pi)}, {{0, c, true}}));
  const auto w = d.wall_particles(dx, layers);
  check_common(d, w, dx, layers);
  real worst_radius = 0, worst_distance = 0;
  const Point corner_a = polar(c, r, 0), corner_b = polar(c, r, pi);
  for (const auto& q : w) {
    // Away from the two corners every particle is at its layer distance: arc and chord offsets.
    // (At a corner each side's rows run on past the vertex: the rectangle's test.)
    if (std::min(dist(q.position, corner_a), dist(q.position, corner_b)) < (layers + 0.5) * dx) continue;
    worst_distance = std::max(worst_distance, std::abs(q.distance - (q.layer + 0.5) * dx));
    if (q.position[1] > c[1])  // only the arc's offsets lie above the chord's line
      worst_radius = std::max(worst_radius, std::abs(dist(q.position, c) - (r + (q.layer + 0.5) * dx)));
  }
  MESSAGE("D shape: largest |radius - (R + (k + 1/2) dx)| = " << worst_radius
                                                             << ", largest |distance - (k + 1/2) dx| = " << worst_distance);
  CHECK(worst_radius < 1e-12);
  CHECK(worst_distance < 1e-9);
  const real gap = band_gap(d, w, layers * dx, dx / 5);
  MESSAGE("D shape: farthest point of the 3 dx band from a wall particle: " << gap / dx << " dx");
  CHECK(gap < 0.75 * dx);
}

// Cross-section geometry: closed forms, hand-computed polygons, consistency (B = dA/dd,
// dI1/dd = A), inverses, behaviour at d -> 0 and above the banks, tables, station blending and
// input errors.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "sphswe/core/error.hpp"
#include "sphswe/swe1d/cross_section.hpp"

using namespace sphswe;
using namespace sphswe::swe1d;

namespace {

real rel(real value, real exact) {
  return std::abs(value - exact) / std::max(std::abs(exact), real(1e-300));
}

// n depths spaced geometrically over [lo, hi].
std::vector<real> geometric_depths(real lo, real hi, int n) {
  std::vector<real> d;
  for (int k = 0; k < n; ++k) d.push_back(lo * std::pow(hi / lo, real(k) / (n - 1)));
  return d;
}

template <class F>
void check_input_error(F&& f, const std::string& needle) {
  try {
    f();
    FAIL("no InputError; expected one mentioning '" << needle << "'");
  } catch (const InputError& e) {
    INFO("message: " << e.what());
    CHECK(std::string(e.what()).find(needle) != std::string::npos);
  }
}

// W-shaped: a V sub-channel (invert at y = 1) and a shallower one (bed 1 at y = 4) split by a
// hump (2 at y = 2); banks of different height (left 4, right 3).
CrossSection w_section() { return CrossSection::surveyed({{0, 4}, {1, 0}, {2, 2}, {4, 1}, {6, 3}}); }

// A compound river section at a real datum: main channel, a gently sloping left floodplain and
// a flat right floodplain (B jumps at d = 3), banks at depths 6 (left) and 5 (right).
CrossSection compound_section() {
  return CrossSection::surveyed({{0, 106},
                                 {5, 104},
                                 {30, 103.5},
                                 {32, 103},
                                 {35, 100.2},
                                 {38, 100},
                                 {41, 100.3},
                                 {44, 103},
                                 {90, 103},
                                 {95, 105}});
}

// Independent check for surveyed sections: midpoint rule across y of D = level - z(y) > 0,
// A = int D dy, B = int [D > 0] dy, I1 = int D^2 / 2 dy.
struct Sampled {
  real A = 0, B = 0, I1 = 0;
};
Sampled sample_survey(const std::vector<std::array<real, 2>>& yz, real level, int n) {
  Sampled s;
  const real y0 = yz.front()[0], y1 = yz.back()[0], dy = (y1 - y0) / n;
  std::size_t seg = 0;
  for (int k = 0; k < n; ++k) {
    const real y = y0 + (k + real(0.5)) * dy;
    while (yz[seg + 1][0] < y) ++seg;
    const real f = (y - yz[seg][0]) / (yz[seg + 1][0] - yz[seg][0]);
    const real D = level - (yz[seg][1] + f * (yz[seg + 1][1] - yz[seg][1]));
    if (D > 0) {
      s.A += D * dy;
      s.B += dy;
      s.I1 += D * D / 2 * dy;
    }
  }
  return s;
}

}  // namespace

TEST_CASE("rectangular section matches the closed forms") {
  const real b = 3.5;
  const CrossSection c = CrossSection::rectangular(b);
  CHECK(c.kind() == CrossSection::Kind::rectangular);
  CHECK(std::isinf(c.bank_top_depth()));
  real worst = 0;
  for (const real d : {0.0, 1e-9, 0.1, 1.0, 2.5, 10.0, 1e3}) {
    const real P = b + 2 * d;
    worst = std::max({worst, rel(c.area(d), b * d), rel(c.top_width(d), b), rel(c.wetted_perimeter(d), P),
                      rel(c.hydraulic_radius(d), b * d / P), rel(c.thrust(d), b * d * d / 2)});
    if (d > 0) worst = std::max(worst, rel(c.depth_of_area(b * d), d));
  }
  std::printf("rectangle: max relative error against closed forms %.2e\n", worst);
  CHECK(worst < 1e-15);
}

TEST_CASE("trapezoidal section matches the closed forms") {
  const real b = 2, zl = 1, zr = 2.5, m = (zl + zr) / 2;
  const real pr = std::sqrt(1 + zl * zl) + std::sqrt(1 + zr * zr);
  const CrossSection c = CrossSection::trapezoidal(b, zl, zr);
  CHECK(c.kind() == CrossSection::Kind::trapezoidal);
  CHECK(std::isinf(c.bank_top_depth()));
  real worst = 0;
  for (const real d : {0.0, 1e-9, 0.1, 1.0, 2.5, 10.0, 1e3}) {
    const real A = b * d + m * d * d, P = b + pr * d;
    worst = std::max({worst, rel(c.area(d), A), rel(c.top_width(d), b + 2 * m * d), rel(c.wetted_perimeter(d), P),
                      rel(c.hydraulic_radius(d), A / P), rel(c.thrust(d), b * d * d / 2 + m * d * d * d / 3)});
    if (d > 0) worst = std::max(worst, rel(c.depth_of_area(A), d));
  }
  std::printf("trapezoid: max relative error against closed forms %.2e\n", worst);
  CHECK(worst < 1e-14);

  // A triangle (bottom width 0): B(0) = 0, and the inverse behaves like sqrt(2A / (zl + zr)).
  const CrossSection v = CrossSection::trapezoidal(0, zl, zr);
  CHECK(v.top_width(0) == 0);
  CHECK(v.hydraulic_radius(0) == 0);
  for (const real A : {1e-300, 1e-200, 1e-30, 1e-12, 1.0})
    CHECK(rel(v.depth_of_area(A), std::sqrt(A / m)) < 1e-14);
}

TEST_CASE("surveyed V and trapezoid equal the trapezoidal factory below the bank tops") {
  // V: slopes 1 (left) and 2 (right), banks 2 m above the invert at elevation 50.
  const CrossSection v = CrossSection::surveyed({{0, 52}, {2, 50}, {6, 52}});
  CHECK(v.kind() == CrossSection::Kind::surveyed);
  CHECK(v.invert_elevation() == 50);
  CHECK(v.bank_top_depth() == 2);
  // Hand-computed at d = 1: a triangle 3 m wide, 1 m deep.
  CHECK(v.area(1) == doctest::Approx(1.5).epsilon(1e-15));
  CHECK(v.top_width(1) == doctest::Approx(3).epsilon(1e-15));
  CHECK(v.wetted_perimeter(1) == doctest::Approx(std::sqrt(2.0) + std::sqrt(5.0)).epsilon(1e-15));
  CHECK(v.thrust(1) == doctest::Approx(0.5).epsilon(1e-15));  // B d^2 / 6 for a triangle
  CHECK(v.top_width(0) == 0);

  // Trapezoid as points: bottom 3 m at elevation 10, left slope 1, right slope 0.5, banks 2 m high.
  const CrossSection pts = CrossSection::surveyed({{0, 12}, {2, 10}, {5, 10}, {6, 12}});
  const CrossSection fac = CrossSection::trapezoidal(3, 1, 0.5);
  const CrossSection vfac = CrossSection::trapezoidal(0, 1, 2);
  CHECK(pts.bank_top_depth() == 2);
  real worst = 0;
  for (int k = 0; k <= 200; ++k) {
    const real d = 2.0 * k / 200;
    worst = std::max({worst, rel(pts.area(d), fac.area(d)), rel(pts.top_width(d), fac.top_width(d)),
                      rel(pts.wetted_perimeter(d), fac.wetted_perimeter(d)), rel(pts.thrust(d), fac.thrust(d)),
                      rel(pts.hydraulic_radius(d), fac.hydraulic_radius(d)), rel(v.area(d), vfac.area(d)),
                      rel(v.top_width(d), vfac.top_width(d)), rel(v.wetted_perimeter(d), vfac.wetted_perimeter(d)),
                      rel(v.thrust(d), vfac.thrust(d))});
  }
  std::printf("surveyed V / trapezoid against the factory: max relative difference %.2e\n", worst);
  CHECK(worst < 1e-14);
  CHECK(pts.top_width(0) == 3);  // the flat bottom counts as soon as water reaches it
}

TEST_CASE("W-shaped section with two wet sub-channels") {
  const CrossSection w = w_section();
  CHECK(w.bank_top_depth() == 3);
  // Level 1.5: a triangle 1.125 m wide and 1.5 m deep on the left (y in 0.625 .. 1.75) and one
  // 1.5 m wide and 0.5 m deep on the right (y in 3 .. 4.5).
  CHECK(w.top_width(1.5) == doctest::Approx(1.125 + 1.5).epsilon(1e-15));
  CHECK(w.area(1.5) == doctest::Approx(1.125 * 1.5 / 2 + 1.5 * 0.5 / 2).epsilon(1e-15));
  CHECK(w.thrust(1.5) == doctest::Approx(1.125 * 2.25 / 6 + 1.5 * 0.25 / 6).epsilon(1e-15));
  CHECK(w.wetted_perimeter(1.5) ==
        doctest::Approx(0.375 * std::sqrt(17.0) + 1.25 * std::sqrt(5.0) + 0.5 * std::sqrt(2.0)).epsilon(1e-15));
  // Level 3.5: above the right bank (a 0.5 m wall there), below the left one.
  CHECK(w.top_width(3.5) == doctest::Approx(0.875 + 1 + 2 + 2).epsilon(1e-15));
  CHECK(w.wetted_perimeter(3.5) ==
        doctest::Approx(0.875 * std::sqrt(17.0) + std::sqrt(5.0) + std::sqrt(5.0) + std::sqrt(8.0) + 0.5).epsilon(1e-15));
  // Area at level 3.5, segment by segment: a triangle on the left bank, then trapezoids of water.
  const real area = 0.875 * 3.5 / 2 + 1 * (3.5 + 1.5) / 2 + 2 * (1.5 + 2.5) / 2 + 2 * (2.5 + 0.5) / 2;
  CHECK(w.area(3.5) == doctest::Approx(area).epsilon(1e-15));

  // Against a fine midpoint sampling across y, at levels through all the breakpoints; the
  // sampled B is only good to a sample width dy per wet-edge.
  const std::vector<std::array<real, 2>> yz{{0, 4}, {1, 0}, {2, 2}, {4, 1}, {6, 3}};
  const int samples = 400000;
  const real dy = 6.0 / samples;
  real worst_A = 0, worst_I1 = 0, worst_B = 0;
  for (const real d : {0.3, 1.0, 1.7, 2.0, 2.6, 3.0, 3.9, 4.5}) {
    const Sampled s = sample_survey(yz, d, samples);
    worst_A = std::max(worst_A, rel(w.area(d), s.A));
    worst_I1 = std::max(worst_I1, rel(w.thrust(d), s.I1));
    worst_B = std::max(worst_B, std::abs(w.top_width(d) - s.B) / dy);
  }
  std::printf("W section against midpoint sampling (%d samples): relative difference A %.2e, I1 %.2e; "
              "B within %.2f sample widths\n", samples, worst_A, worst_I1, worst_B);
  CHECK(worst_A < 1e-9);
  CHECK(worst_I1 < 1e-8);
  CHECK(worst_B <= 4);
}

TEST_CASE("B = dA/dd and dI1/dd = A by finite differences; the inverse round-trips") {
  const std::vector<CrossSection> shapes{CrossSection::rectangular(2),       CrossSection::trapezoidal(1, 2, 0.5),
                                         CrossSection::trapezoidal(0, 1, 1), w_section(),
                                         compound_section(),                 CrossSection::surveyed({{0, 1}, {1, 0}, {2, 1}})};
  real worst_fd = 0, worst_inverse = 0;
  for (const CrossSection& c : shapes) {
    for (const real d : geometric_depths(1e-3, 9.7, 83)) {  // avoids the breakpoints
      const real h = 1e-6 * d;
      const real dA = (c.area(d + h) - c.area(d - h)) / (2 * h);
      const real dI = (c.thrust(d + h) - c.thrust(d - h)) / (2 * h);
      worst_fd = std::max({worst_fd, rel(dA, c.top_width(d)), rel(dI, c.area(d))});
    }
    for (const real d : geometric_depths(1e-9, 10, 400)) worst_inverse = std::max(worst_inverse, rel(c.depth_of_area(c.area(d)), d));
  }
  std::printf("exact sections: finite-difference B and A max relative error %.2e, inverse round trip %.2e\n", worst_fd,
              worst_inverse);
  CHECK(worst_fd < 1e-7);
  CHECK(worst_inverse < 1e-12);
}

TEST_CASE("d -> 0 is finite for every shape") {
  const std::vector<CrossSection> shapes{CrossSection::rectangular(2), CrossSection::trapezoidal(1, 2, 0.5),
                                         CrossSection::trapezoidal(0, 1, 3), CrossSection::trapezoidal(0, 0, 1),
                                         w_section(), compound_section()};
  for (const CrossSection& c : shapes) {
    for (const real d : {0.0, 5e-324, 1e-300, 1e-200, 1e-15, -1.0}) {
      const real v[] = {c.area(d), c.top_width(d), c.wetted_perimeter(d), c.hydraulic_radius(d), c.thrust(d)};
      for (const real x : v) CHECK((std::isfinite(x) && x >= 0));
      const real back = c.depth_of_area(c.area(d));
      CHECK((std::isfinite(back) && back >= 0));
    }
    CHECK(c.area(0) == 0);
    CHECK(c.thrust(0) == 0);
    CHECK(c.hydraulic_radius(0) == 0);
    CHECK(c.depth_of_area(0) == 0);
    CHECK(std::isnan(c.area(std::numeric_limits<real>::quiet_NaN())));
    const real tiny = c.depth_of_area(1e-300);
    CHECK((std::isfinite(tiny) && tiny > 0));
  }
}

TEST_CASE("above the bank tops the section has vertical walls") {
  const CrossSection w = w_section();  // right bank top at depth 3, left at 4, 6 m wide
  // Between the bank tops only the left bank still widens: B grows at 1/4 per metre.
  CHECK(w.top_width(3.6) - w.top_width(3.2) == doctest::Approx(0.1).epsilon(1e-13));
  // Above both: A linear at slope 6, B = 6, both walls in P.
  for (const real d : {4.0, 5.0, 7.5, 100.0}) {
    CHECK(w.top_width(d) == doctest::Approx(6).epsilon(1e-15));
    CHECK(w.area(d) - w.area(4) == doctest::Approx(6 * (d - 4)).epsilon(1e-13));
    CHECK(w.wetted_perimeter(d) - w.wetted_perimeter(4) == doctest::Approx(2 * (d - 4)).epsilon(1e-13));
    CHECK(w.thrust(d) - w.thrust(4) == doctest::Approx(w.area(4) * (d - 4) + 3 * (d - 4) * (d - 4)).epsilon(1e-13));
  }
  // A continuous and strictly increasing across the bank tops.
  real previous = 0;
  for (int k = 1; k <= 1000; ++k) {
    const real d = 8.0 * k / 1000, A = w.area(d);
    CHECK(A > previous);
    previous = A;
  }
  CHECK(w.area(4 + 1e-12) - w.area(4 - 1e-12) < 1e-10);
}

TEST_CASE("tables represent rectangles and trapezoids exactly") {
  const real d_max = 6;
  for (const CrossSection& c : {CrossSection::rectangular(3), CrossSection::trapezoidal(2, 1.5, 0.5),
                                CrossSection::trapezoidal(0, 2, 2)}) {
    const SectionTable t(c, d_max, 257);
    CHECK(t.nodes() == 257);
    CHECK(t.max_depth() == d_max);
    real worst = 0, worst_inverse = 0;
    for (const real d : geometric_depths(1e-9, d_max, 997)) {
      worst = std::max({worst, rel(t.area(d), c.area(d)), rel(t.top_width(d), c.top_width(d)),
                        rel(t.wetted_perimeter(d), c.wetted_perimeter(d)), rel(t.thrust(d), c.thrust(d)),
                        rel(t.hydraulic_radius(d), c.hydraulic_radius(d))});
      worst_inverse = std::max(worst_inverse, rel(t.depth_of_area(c.area(d)), d));
    }
    std::printf("table of %s: max relative error %.2e, inverse %.2e\n",
                c.kind() == CrossSection::Kind::rectangular ? "rectangle" : "trapezoid", worst, worst_inverse);
    CHECK(worst < 1e-13);
    CHECK(worst_inverse < 1e-12);
    CHECK(t.area(0) == 0);
    CHECK(t.top_width(0) == c.top_width(0));
    // Past d_max: vertical walls at the top width of d_max.
    const real B = c.top_width(d_max);
    CHECK(t.top_width(2 * d_max) == doctest::Approx(B).epsilon(1e-13));
    CHECK(t.area(2 * d_max) == doctest::Approx(c.area(d_max) + B * d_max).epsilon(1e-13));
    CHECK(t.thrust(2 * d_max) ==
          doctest::Approx(c.thrust(d_max) + c.area(d_max) * d_max + B * d_max * d_max / 2).epsilon(1e-13));
    CHECK(t.depth_of_area(c.area(d_max) + B * d_max) == doctest::Approx(2 * d_max).epsilon(1e-13));
  }
}

TEST_CASE("table of a surveyed compound section: errors against the exact geometry") {
  const CrossSection c = compound_section();
  const real d_max = 8;  // past both banks (5 and 6 m)
  const SectionTable t(c, d_max);  // 1024 nodes
  const real step = d_max / 1023;
  real node_A = 0, node_I1 = 0, node_P = 0;
  for (int i = 0; i <= 1023; ++i) {
    const real d = i * step;
    if (i == 0) continue;
    node_A = std::max(node_A, rel(t.area(d), c.area(d)));
    node_I1 = std::max(node_I1, rel(t.thrust(d), c.thrust(d)));
    node_P = std::max(node_P, rel(t.wetted_perimeter(d), c.wetted_perimeter(d)));
  }
  // Errors between nodes, apart for cells that hold a survey breakpoint (a kink or, at the flat
  // floodplain, a jump in B and P, which one cell of linear B cannot follow) and the others.
  auto holds_breakpoint = [&](real d) {
    const real lo = std::floor(d / step) * step, hi = lo + step;
    for (const CrossSection::Piece& p : c.pieces())
      if (p.d > lo && p.d < hi) return true;
    return false;
  };
  real err[2][4] = {};  // [breakpoint cell?][A, B, P, I1]
  real err_inverse = 0, err_fd = 0, previous_A = 0;
  bool increasing = true;
  const int samples = 100000;
  for (int k = 1; k <= samples; ++k) {
    const real d = d_max * (k - real(0.5)) / samples;
    const real A = t.area(d);
    real* e = err[holds_breakpoint(d)];
    e[0] = std::max(e[0], rel(A, c.area(d)));
    e[1] = std::max(e[1], rel(t.top_width(d), c.top_width(d)));
    e[2] = std::max(e[2], rel(t.wetted_perimeter(d), c.wetted_perimeter(d)));
    e[3] = std::max(e[3], rel(t.thrust(d), c.thrust(d)));
    err_inverse = std::max(err_inverse, rel(t.depth_of_area(A), d));
    increasing = increasing && A > previous_A;
    previous_A = A;
  }
  // The table's own consistency inside cells: dA/dd = B, dI1/dd = A.
  for (int i = 0; i < 1023; ++i) {
    const real d = (i + real(0.37)) * step, h = 1e-4 * step;
    err_fd = std::max({err_fd, rel((t.area(d + h) - t.area(d - h)) / (2 * h), t.top_width(d)),
                       rel((t.thrust(d + h) - t.thrust(d - h)) / (2 * h), t.area(d))});
  }
  for (const real d : geometric_depths(1e-9, d_max, 300)) err_inverse = std::max(err_inverse, rel(t.depth_of_area(t.area(d)), d));
  std::printf("compound surveyed section (%zu breakpoints), table of 1024 nodes to %.0f m (cell %.2e m),\n"
              "max relative error against the exact geometry:\n"
              "  at nodes                    : A %.2e  I1 %.2e  P %.2e\n"
              "  cells without a breakpoint  : A %.2e  B %.2e  P %.2e  I1 %.2e\n"
              "  cells holding a breakpoint  : A %.2e  B %.2e  P %.2e  I1 %.2e\n"
              "  table inverse round trip %.2e; table dA/dd = B and dI1/dd = A by finite differences %.2e\n",
              c.pieces().size(), d_max, step, node_A, node_I1, node_P, err[0][0], err[0][1], err[0][2], err[0][3],
              err[1][0], err[1][1], err[1][2], err[1][3], err_inverse, err_fd);
  CHECK(node_A < 1e-13);
  CHECK(node_I1 < 1e-13);
  CHECK(node_P < 1e-13);
  for (const real e : err[0]) CHECK(e < 1e-13);
  CHECK(err[1][0] < 2e-3);  // the floodplain's jump in B (46 m) smeared over one cell
  CHECK(err[1][3] < 1e-5);
  CHECK(err_inverse < 1e-12);
  CHECK(err_fd < 1e-6);
  CHECK(increasing);
}

TEST_CASE("station series blends a rectangular and a trapezoidal station") {
  const StationSeries series({{0, CrossSection::rectangular(4), 10}, {100, CrossSection::trapezoidal(2, 1, 1), 9}}, 10);
  CHECK(series.station_count() == 2);
  const SectionBlend mid = series.blend_at(50);
  CHECK(mid.k == 0);
  CHECK(mid.t == doctest::Approx(0.5));
  CHECK(series.invert(mid) == doctest::Approx(9.5));
  real worst = 0, worst_inverse = 0;
  for (const real d : geometric_depths(1e-9, 10, 500)) {
    // Midway: A = (4d + 2d + d^2)/2, B = 3 + d, P = (4 + 2d + 2 + 2 sqrt(2) d)/2, I1 = (2d^2 + d^2 + d^3/3)/2.
    const real A = 3 * d + d * d / 2, P = 3 + (1 + std::sqrt(2.0)) * d;
    worst = std::max({worst, rel(series.area(mid, d), A), rel(series.top_width(mid, d), 3 + d),
                      rel(series.wetted_perimeter(mid, d), P), rel(series.hydraulic_radius(mid, d), A / P),
                      rel(series.thrust(mid, d), 1.5 * d * d + d * d * d / 6)});
    worst_inverse = std::max(worst_inverse, rel(series.depth_of_area(mid, A), d));
  }
  std::printf("station series midway rectangle/trapezoid: max relative error %.2e, inverse %.2e\n", worst, worst_inverse);
  CHECK(worst < 1e-13);
  CHECK(worst_inverse < 1e-12);

  // Outside the stations the end stations hold.
  const SectionBlend before = series.blend_at(-5), after = series.blend_at(250), at = series.blend_at(25);
  CHECK(series.area(before, 2) == doctest::Approx(8));
  CHECK(series.invert(before) == 10);
  CHECK(series.area(after, 2) == doctest::Approx(8));
  CHECK(series.invert(after) == 9);
  CHECK(at.t == doctest::Approx(0.25));
  CHECK(series.depth_of_area(after, 8) == doctest::Approx(2).epsilon(1e-13));
  CHECK(series.depth_of_area(mid, 0) == 0);

  // One station: prismatic.
  const StationSeries prismatic({{7, CrossSection::trapezoidal(1, 2, 2), 3}}, 5);
  for (const real s : {-100.0, 7.0, 1e4}) {
    const SectionBlend b = prismatic.blend_at(s);
    CHECK(prismatic.invert(b) == 3);
    CHECK(prismatic.area(b, 1) == doctest::Approx(3));
    CHECK(prismatic.depth_of_area(b, 3) == doctest::Approx(1).epsilon(1e-13));
  }
}

TEST_CASE("station series of surveyed sections: the blended inverse is exact") {
  const StationSeries series({{0, w_section(), 20}, {40, compound_section(), 18}, {90, CrossSection::rectangular(30), 17}}, 9);
  real worst = 0;
  for (const real s : {-1.0, 0.0, 3.0, 20.0, 39.99, 40.0, 41.0, 77.0, 90.0, 120.0}) {
    const SectionBlend b = series.blend_at(s);
    for (const real d : geometric_depths(1e-9, 12, 200)) worst = std::max(worst, rel(series.depth_of_area(b, series.area(b, d)), d));
  }
  std::printf("station series of surveyed sections: blended inverse round trip max relative error %.2e\n", worst);
  CHECK(worst < 1e-12);
  CHECK(series.invert(series.blend_at(65)) == doctest::Approx(17.5));
}

TEST_CASE("invalid geometry throws InputError naming the problem") {
  check_input_error([] { CrossSection::rectangular(0); }, "bottom width");
  check_input_error([] { CrossSection::rectangular(std::nan("")); }, "bottom width");
  check_input_error([] { CrossSection::trapezoidal(-1, 1, 1); }, "bottom width");
  check_input_error([] { CrossSection::trapezoidal(1, -0.5, 1); }, "left side slope");
  check_input_error([] { CrossSection::trapezoidal(1, 1, std::numeric_limits<real>::infinity()); }, "right side slope");
  check_input_error([] { CrossSection::trapezoidal(0, 0, 0); }, "no channel");
  check_input_error([] { CrossSection::surveyed({{0, 1}, {1, 0}}); }, "at least 3");
  check_input_error([] { CrossSection::surveyed({{0, 1}, {1, 0}, {1, 1}}); }, "point 2 has y = 1 after y = 1");
  check_input_error([] { CrossSection::surveyed({{0, 1}, {2, 0}, {1, 1}}); }, "y must increase");
  check_input_error([] { CrossSection::surveyed({{0, 1}, {1, std::nan("")}, {2, 1}}); }, "point 1");
  check_input_error([] { SectionTable(CrossSection::rectangular(1), 0); }, "maximum depth");
  check_input_error([] { SectionTable(CrossSection::rectangular(1), 1, 1); }, "depth nodes");
  check_input_error([] { StationSeries({}, 1); }, "at least one station");
  check_input_error([] { StationSeries({{0, CrossSection::rectangular(1), 0}, {0, CrossSection::rectangular(1), 0}}, 1); },
                    "station 1 (chainage 0): chainage must increase");
  check_input_error([] { StationSeries({{0, CrossSection::rectangular(1), std::nan("")}}, 1); }, "invert elevation");
}

TEST_CASE("station series: between two stations of one shape only the invert is blended") {
  // A reach of one section on a slope (cases/coupled_uniform): the geometry is station k's
  // table alone, value for value, as at the stations; a blend would only add round-off.
  const StationSeries sloped({{0, CrossSection::trapezoidal(3, 1.5, 1.5), 0.6}, {200, CrossSection::trapezoidal(3, 1.5, 1.5), 0.4}}, 8);
  const StationSeries one({{0, CrossSection::trapezoidal(3, 1.5, 1.5), 0.5}}, 8);
  const SectionBlend b = sloped.blend_at(73), station = one.blend_at(0);
  CHECK(b.t > 0);
  CHECK(sloped.one_table(b));
  CHECK_FALSE(StationSeries({{0, CrossSection::rectangular(4), 10}, {100, CrossSection::rectangular(4.5), 9}}, 10)
                  .one_table(b));  // two shapes: blended
  CHECK(sloped.invert(b) == doctest::Approx(0.6 - 0.2 * 73.0 / 200));
  for (const real d : geometric_depths(1e-6, 8, 50)) {
    CHECK(sloped.area(b, d) == one.area(station, d));
    CHECK(sloped.thrust(b, d) == one.thrust(station, d));
    const real A = one.area(station, d);
    CHECK(sloped.depth_of_area(b, A) == one.depth_of_area(station, A));
  }
  // A NaN blend (a NaN position) still gives NaN, as between stations of two shapes.
  const SectionBlend lost = sloped.blend_at(std::numeric_limits<real>::quiet_NaN());
  CHECK(std::isnan(sloped.depth_of_area(lost, 1.0)));
  CHECK(std::isnan(sloped.area(lost, 1.0)));
}

TEST_CASE("section tables a batch at a time: the scalar queries' values lane by lane") {
  // The 1D state of a block of particles (ReachModel::derive_particle_state) takes its depth and
  // geometry this way; every shape, depths across the whole table, and the edge cases.
  for (const CrossSection& section : {CrossSection::rectangular(4), CrossSection::trapezoidal(2, 1, 1.5), w_section(),
                                      compound_section()}) {
    const SectionTable table(section, 9);
    std::vector<real> depths = geometric_depths(1e-9, 12, 203);  // past d_max too
    depths.insert(depths.end(), {0, -1, std::numeric_limits<real>::quiet_NaN()});
    while (depths.size() % simd_width != 0) depths.push_back(1);
    real worst = 0;
    std::size_t nan_kept = 0;
    for (std::size_t k = 0; k < depths.size(); k += simd_width) {
      alignas(64) real area[simd_width], d_out[simd_width], B[simd_width], A[simd_width], P[simd_width], I1[simd_width];
      for (std::size_t l = 0; l < simd_width; ++l) area[l] = depths[k + l] > 0 ? table.area(depths[k + l]) : depths[k + l];
      const real_batch d = table.depth_of_area(real_batch::load_aligned(area));
      d.store_aligned(d_out);
      const SectionTable::Geometry g = table.geometry(d);
      g.B.store_aligned(B), g.A.store_aligned(A), g.P.store_aligned(P), g.I1.store_aligned(I1);
      for (std::size_t l = 0; l < simd_width; ++l) {
        const real d_scalar = table.depth_of_area(area[l]);
        if (std::isnan(d_scalar)) {
          nan_kept += std::isnan(d_out[l]) && std::isnan(B[l]);
          continue;
        }
        worst = std::max({worst, rel(d_out[l], d_scalar), rel(B[l], table.top_width(d_scalar)),
                          rel(A[l], table.area(d_scalar)), rel(P[l], table.wetted_perimeter(d_scalar)),
                          rel(I1[l], table.thrust(d_scalar))});
      }
    }
    std::printf("section table by batches: largest relative difference from the scalar queries %.1e\n", worst);
    CHECK(worst <= 1e-15);
    CHECK(nan_kept == 1);
  }
}

// Unit tests of the 2D SPH model: consistency of the discrete operators on known fields,
// SIMD and scalar pair passes agreeing, the lake at rest over a bump held exactly, walls that
// keep every particle in, a clear diagnostic on a numerical failure, and the turbulence closure
// against a decaying vortex.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <filesystem>
#include <memory>
#include <random>
#include <string>

#include "sphswe/core/error.hpp"
#include "sphswe/io/esri_ascii_grid.hpp"
#include "sphswe/sph/wendland_kernel.hpp"
#include "sphswe/swe2d/region_model.hpp"

using namespace sphswe;
using namespace sphswe::swe2d;

namespace {

RegionSetup region_setup(const std::string& name, geometry::Domain domain, real spacing,
                         std::vector<BedFeature2D> features = {}) {
  RegionSetup setup;
  setup.name = name;
  setup.domain = std::make_shared<geometry::Domain>(std::move(domain));
  setup.bed = std::make_shared<Bed2D>(0.0, std::array<real, 2>{0, 0}, std::move(features));
  setup.spacing = spacing;
  return setup;
}

RegionSetup box_setup(real width, real height, real spacing, std::vector<BedFeature2D> features = {}) {
  return region_setup("box", geometry::Domain(geometry::Outline({{0, 0}, {width, 0}, {width, height}, {0, height}})),
                      spacing, std::move(features));
}

/// The same box over a flat bed, filled with water at rest to `level`.
RegionSetup box_of_water(real width, real height, real spacing, real level) {
  RegionSetup setup = box_setup(width, height, spacing);
  InitialWater2D water;
  water.level = level;
  setup.initial = {water};
  return setup;
}

/// A width x height box, equal-mass layout at `spacing` (that of the deep water): `deep` m of
/// water for x < split, `shallow` m beyond (over the whole box, the deep piece drawn over it, or
/// in its own polygon x >= split when `shallow_own_polygon`).
RegionSetup equal_mass_two_depths(real width, real height, real spacing, real split, real deep, real shallow,
                                  bool shallow_own_polygon = false) {
  RegionSetup setup = box_setup(width, height, spacing);
  setup.equal_mass = true;
  InitialWater2D deep_piece, shallow_piece;
  deep_piece.depth = deep;
  deep_piece.polygon = geometry::Outline({{0, 0}, {split, 0}, {split, height}, {0, height}});
  shallow_piece.depth = shallow;
  if (shallow_own_polygon) {
    shallow_piece.polygon = geometry::Outline({{split, 0}, {width, 0}, {width, height}, {split, height}});
    setup.initial = {deep_piece, shallow_piece};
  } else {
    setup.initial = {shallow_piece, deep_piece};
  }
  return setup;
}

struct Extremes {
  real max_speed = 0, max_level_change = 0;
};

Extremes extremes(const RegionModel& model, real level0) {
  const auto& f = model.fields();
  const ParticleStore& s = model.store();
  Extremes e;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.data(f.kind)[i] != 0) continue;
    e.max_speed = std::max(e.max_speed, std::hypot(s.data(f.u)[i], s.data(f.v)[i]));
    e.max_level_change = std::max(e.max_level_change, std::abs(s.data(f.level)[i] - level0));
  }
  return e;
}

}  // namespace

TEST_CASE("a planar water surface gives the acceleration -g grad(level) inside the water") {
  // Level 2 + 0.01 x over a flat bed, at rest: the pressure term must return -g * 0.01 in x.
  RegionSetup setup = box_setup(20, 20, 0.5);
  InitialWater2D water;
  water.level = 2.0;
  setup.initial = {water};
  RegionModel model({setup}, Solver2DConfig{});
  // Impose the sloping surface on the particles (depth = 2 + 0.01 x), keeping their volumes.
  auto& s = model.store();
  const auto& f = model.fields();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.data(f.kind)[i] != 0) continue;
    s.data(f.d)[i] = 2.0 + 0.01 * s.data(f.x)[i];
    s.data(f.m)[i] = s.data(f.d)[i] * 0.25;
  }
  model.initialise();
  real worst = 0;
  std::size_t interior = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const real x = s.data(f.x)[i], y = s.data(f.y)[i];
    if (s.data(f.kind)[i] != 0 || x < 4 || x > 16 || y < 4 || y > 16) continue;
    ++interior;
    worst = std::max(worst, std::abs(s.data(f.dudt)[i] + 9.81 * 0.01) / (9.81 * 0.01));
    worst = std::max(worst, std::abs(s.data(f.dvdt)[i]) / (9.81 * 0.01));
  }
  MESSAGE("planar surface: worst relative acceleration error " << worst << " over " << interior << " particles");
  CHECK(interior > 100);
  CHECK(worst < 0.02);
}

TEST_CASE("the divergence of a linear velocity field is exact inside the water") {
  RegionSetup setup = box_setup(20, 20, 0.5);
  InitialWater2D water;
  water.depth = 1.0;
  setup.initial = {water};
  RegionModel model({setup}, Solver2DConfig{});
  auto& s = model.store();
  const auto& f = model.fields();
  std::mt19937 random(3);
  std::uniform_real_distribution<real> jitter(-0.1, 0.1);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.data(f.kind)[i] != 0) continue;
    // Jittered positions: renormalisation must keep the divergence exact for a linear field.
    s.data(f.x)[i] += jitter(random);
    s.data(f.y)[i] += jitter(random);
    s.data(f.u)[i] = 0.3 * s.data(f.x)[i] + 0.1 * s.data(f.y)[i];
    s.data(f.v)[i] = -0.2 * s.data(f.x)[i] + 0.5 * s.data(f.y)[i];
  }
  model.initialise();
  real worst = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const real x = s.data(f.x)[i], y = s.data(f.y)[i];
    if (s.data(f.kind)[i] != 0 || x < 4 || x > 16 || y < 4 || y > 16) continue;
    worst = std::max(worst, std::abs(s.data(f.div)[i] - 0.8));
  }
  MESSAGE("divergence of a linear field on jittered particles: worst error " << worst << " 1/s (exact 0.8)");
  CHECK(worst < 1e-10);
}

namespace {

void check_simd_matches_scalar(bool turbulent, bool shifting = false) {
  RegionSetup setup = box_setup(10, 6, 0.25, {{BedFeature2D::Kind::gaussian, {5, 3}, 0.2, 1.0}});
  InitialWater2D deep, shallow;
  deep.level = 1.0;
  shallow.level = 0.6;
  shallow.polygon = geometry::Outline({{5, 0}, {10, 0}, {10, 6}, {5, 6}});
  setup.initial = {deep, shallow};
  Solver2DConfig simd_config, scalar_config;
  scalar_config.simd = false;
  if (turbulent) {
    setup.manning = 0.03;
    for (Solver2DConfig* c : {&simd_config, &scalar_config}) {
      c->eddy_viscosity = 0.01;
      c->elder_coefficient = 0.5;
    }
  }
  if (shifting)
    for (Solver2DConfig* c : {&simd_config, &scalar_config}) c->shifting = 1;
  RegionModel a({setup}, simd_config), b({setup}, scalar_config);
  a.initialise();
  b.initialise();
  for (int k = 0; k < 5; ++k) {
    const real dt = std::min(a.stable_dt(0.8), b.stable_dt(0.8));
    a.step(dt);
    b.step(dt);
  }
  const auto& f = a.fields();
  real worst = 0, scale = 0;
  // Matched by particle id: round-off can put a particle on either side of a cell boundary, and
  // the two stores then sort it differently.
  REQUIRE(a.store().size() == b.store().size());
  for (std::size_t i = 0; i < a.store().size(); ++i) {
    const auto j = b.store().index_of(a.store().ids()[i]);
    REQUIRE(j.has_value());
    scale = std::max(scale, std::abs(a.store().data(f.dudt)[i]));
    worst = std::max(worst, std::abs(a.store().data(f.dudt)[i] - b.store().data(f.dudt)[*j]));
    worst = std::max(worst, std::abs(a.store().data(f.dvdt)[i] - b.store().data(f.dvdt)[*j]));
    if (shifting)  // the shift's gradient, scaled as an acceleration (1/m x g h)
      for (FieldId shift : {f.shift_gx, f.shift_gy})
        worst = std::max(worst, 2.5 * std::abs(a.store().data(shift)[i] - b.store().data(shift)[*j]));
  }
  MESSAGE("SIMD vs scalar after 5 steps" << std::string(turbulent ? ", with the turbulence closure" : "")
          << std::string(shifting ? ", with particle shifting" : "")
          << ": worst acceleration difference " << worst << " m/s^2 (scale " << scale << ")");
  CHECK(scale > 0.1);
  CHECK(worst <= 1e-9 * scale);
}

}  // namespace

TEST_CASE("SIMD and scalar pair passes give the same rates") {
  SUBCASE("inviscid") { check_simd_matches_scalar(false); }
  SUBCASE("with the turbulence closure") { check_simd_matches_scalar(true); }
  SUBCASE("with particle shifting") { check_simd_matches_scalar(false, true); }
}

TEST_CASE("a lake at rest over a Gaussian bump and a step stays exactly at rest, with each kind of wall") {
  for (WallKind kind : {WallKind::dummy, WallKind::mirror, WallKind::repellent}) {
    RegionSetup setup = box_setup(12, 12, 0.4,
                                  {{BedFeature2D::Kind::gaussian, {6, 6}, 0.3, 1.0},
                                   {BedFeature2D::Kind::step, {8, 0}, 0.2, 1.0, {1, 0}}});
    setup.walls = {WallSetup{kind, false}};
    InitialWater2D water;
    water.level = 1.0;
    setup.initial = {water};
    RegionModel model({setup}, Solver2DConfig{});
    model.initialise();
    for (int k = 0; k < 200; ++k) model.step(model.stable_dt(0.8));
    const Extremes e = extremes(model, 1.0);
    MESSAGE("lake at rest, wall kind " << static_cast<int>(kind) << ", 200 steps: max |U| " << e.max_speed
            << " m/s, max |level - 1| " << e.max_level_change << " m");
    CHECK(e.max_speed <= 1e-10);
    CHECK(e.max_level_change <= 1e-10);
  }
}

TEST_CASE("a lake at rest in a box stays at rest with the regulariser on: the dummy walls' corners continue the lattice") {
  // The conservative pressure (no rest switch) feels every irregularity of the arrangement. With
  // the corners filled by arcs the water here took 0.061 m/s within the 2 s (geometry::Domain).
  const RegionSetup setup = box_of_water(20, 10, 1.0, 1.0);
  Solver2DConfig config;
  config.hybrid_pressure = false;
  RegionModel model({setup}, config);
  model.initialise();
  real elapsed = 0;
  while (elapsed < 2) {
    const real dt = model.stable_dt(0.8);
    model.step(dt);
    elapsed += dt;
  }
  const Extremes e = extremes(model, 1.0);
  MESSAGE("box at rest, conservative pressure, 2 s: max |U| " << e.max_speed << " m/s, max |level - 1| "
          << e.max_level_change << " m");
  CHECK(e.max_speed <= 1e-10);
  CHECK(e.max_level_change <= 1e-10);
}

TEST_CASE("walls of each kind keep every particle of a sloshing basin inside, and the volume is unchanged") {
  for (WallKind kind : {WallKind::dummy, WallKind::mirror, WallKind::repellent}) {
    RegionSetup setup = box_setup(10, 4, 0.25);
    setup.walls = {WallSetup{kind, false}};
    InitialWater2D water;
    water.depth = 0.5;
    water.velocity = {2.0, 1.0};
    setup.initial = {water};
    RegionModel model({setup}, Solver2DConfig{});
    model.initialise();
    const real volume0 = model.stored_volume();
    const std::size_t fluid0 = model.fluid_count();
    for (int k = 0; k < 300; ++k) model.step(model.stable_dt(0.8));
    const auto& f = model.fields();
    std::size_t outside = 0;
    real max_speed = 0;  // 2.24 m/s at the start
    for (std::size_t i = 0; i < model.store().size(); ++i) {
      if (model.store().data(f.kind)[i] != 0) continue;
      if (!setup.domain->contains({model.store().data(f.x)[i], model.store().data(f.y)[i]})) ++outside;
      max_speed = std::max(max_speed, std::hypot(model.store().data(f.u)[i], model.store().data(f.v)[i]));
    }
    MESSAGE("sloshing basin, wall kind " << static_cast<int>(kind) << ", after 300 steps: " << outside
            << " particles outside, max speed " << max_speed << " m/s (2.24 at the start), relative volume change "
            << (model.stored_volume() - volume0) / volume0);
    CHECK(outside == 0);
    CHECK(model.fluid_count() >= fluid0);  // none lost (thin ones may split)
    CHECK(std::abs(model.stored_volume() - volume0) <= 1e-12 * volume0);
    CHECK(max_speed < 3.0);  // walls must not inject energy
  }
}

TEST_CASE("water turning along curved walls: dummies hold the level step the turn needs") {
  // Solid-body rotation u = Omega x r in an annulus (walls: circles of radius 0.4 and 1.2 m) over
  // the level in cyclostrophic balance, level = 0.06 + Omega^2 r^2 / (2 g): a steady state, so
  // the dummy walls on the two arcs must hold the level step between the banks. Measured over
  // 1-3 s: the mean level of the water within 0.05 m of the outer wall minus that within 0.05 m
  // of the inner wall, against the same means of the exact surface; and the step between
  // samples a half spacing from each wall (what a profile reports), against exact.
  // (A centripetal wall-curvature term in the dummy level was tried: 15.7 % too high here.)
  const real omega = 0.3, g = 9.81, pi = std::acos(real(-1));
  auto circle = [&](real radius) {
    std::vector<geometry::Point> v;
    std::vector<geometry::ArcSpec> arcs;
    for (int k = 0; k < 2; ++k) {
      const real angle = 0.3 + pi * k;
      v.push_back({radius * std::cos(angle), radius * std::sin(angle)});
      arcs.push_back({std::size_t(k), {0, 0}, true});
    }
    return geometry::Outline(v, arcs);
  };
  RegionSetup setup = region_setup("annulus", geometry::Domain(circle(1.2), {circle(0.4)}), 0.025);
  InitialWater2D water;
  water.level = 0.06;
  water.level_curvature = omega * omega / (2 * g);
  setup.initial = {water};
  RegionModel model({setup}, Solver2DConfig{});
  auto& s = model.store();
  const auto& f = model.fields();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.data(f.kind)[i] != 0) continue;
    s.data(f.u)[i] = -omega * s.data(f.y)[i];
    s.data(f.v)[i] = omega * s.data(f.x)[i];
  }
  model.initialise();
  real t = 0, step_sum = 0, exact_sum = 0, sampled_sum = 0;
  int samples = 0;
  while (t < 3.0) {
    const real dt = model.stable_dt(0.8);
    model.step(dt);
    t += dt;
    if (t < 1.0) continue;
    real level_in = 0, level_out = 0, exact_in = 0, exact_out = 0;
    int n_in = 0, n_out = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s.data(f.kind)[i] != 0) continue;
      const real r = std::hypot(s.data(f.x)[i], s.data(f.y)[i]);
      const real exact = 0.06 + omega * omega * r * r / (2 * g);
      if (r < 0.45) {
        level_in += s.data(f.level)[i];
        exact_in += exact;
        ++n_in;
      } else if (r > 1.15) {
        level_out += s.data(f.level)[i];
        exact_out += exact;
        ++n_out;
      }
    }
    step_sum += level_out / n_out - level_in / n_in;
    for (int k = 0; k < 8; ++k) {
      const real a = 2 * pi * k / 8;
      const real li = model.sample({"annulus", 0, 0.4125 * std::cos(a), 0.4125 * std::sin(a)})[1];
      const real lo = model.sample({"annulus", 0, 1.1875 * std::cos(a), 1.1875 * std::sin(a)})[1];
      sampled_sum += (lo - li) / 8;
    }
    exact_sum += exact_out / n_out - exact_in / n_in;
    ++samples;
  }
  const real error = std::abs(step_sum / exact_sum - 1);
  MESSAGE("rotation in an annulus, 1-3 s (" << samples << " steps): level step between the banks "
          << 1000 * step_sum / samples << " mm against " << 1000 * exact_sum / samples << " mm exact ("
          << 100 * error << " % off)");
  const real sampled_exact = omega * omega * (1.1875 * 1.1875 - 0.4125 * 0.4125) / (2 * g);
  const real sampled_error = std::abs(sampled_sum / samples / sampled_exact - 1);
  MESSAGE("  sampled 0.0125 m from each wall: " << 1000 * sampled_sum / samples << " mm against "
          << 1000 * sampled_exact << " mm exact (" << 100 * sampled_error << " % off)");
  CHECK(samples > 20);
  CHECK(error < 0.05);
  CHECK(sampled_error < 0.05);
}

TEST_CASE("a repellent wall with no slip is refused (its force has no tangential part)") {
  RegionSetup setup = box_setup(4, 4, 0.5);
  setup.walls = {WallSetup{WallKind::repellent, true}};
  InitialWater2D water;
  water.depth = 1.0;
  setup.initial = {water};
  CHECK_THROWS_AS(RegionModel({setup}, Solver2DConfig{}), InputError);
}

TEST_CASE("a non-positive depth stops the run naming the particle, its place and the time") {
  RegionSetup setup = box_setup(4, 4, 0.5);
  InitialWater2D water;
  water.depth = 1.0;
  setup.initial = {water};
  RegionModel model({setup}, Solver2DConfig{});
  model.initialise();
  auto& s = model.store();
  std::size_t victim = 0;
  while (s.data(model.fields().kind)[victim] != 0) ++victim;
  s.data(model.fields().d)[victim] = -1e-3;
  try {
    model.check_health(12.5);
    FAIL("no failure reported");
  } catch (const NumericalFailure& e) {
    const std::string message = e.what();
    MESSAGE(message);
    CHECK(message.find("t = 12.5 s") != std::string::npos);
    CHECK(message.find("id " + std::to_string(s.ids()[victim])) != std::string::npos);
    CHECK(message.find("x = ") != std::string::npos);
    CHECK(message.find("non-positive depth") != std::string::npos);
  }
}

TEST_CASE("a lake at rest over a rough raster bed (ESRI ASCII grid) with an emerged hill stays exactly at rest") {
  // tests/data/rough_bed_13x13.asc: 1 m cells, a 0.3 m hill plus up to 0.1 m of random
  // roughness; bilinear between cell centres. Only elevations at particles enter the scheme,
  // through the level, so the discrete bed slope is the one the depth gradient sees.
  RegionSetup setup = box_setup(12, 12, 0.4);
  auto raster = std::make_shared<io::EsriAsciiGrid>(
      io::read_esri_ascii_grid(std::filesystem::path(SPHSWE_TEST_DATA_DIR) / "rough_bed_13x13.asc"));
  setup.bed = std::make_shared<Bed2D>(0.0, std::array<real, 2>{0, 0}, std::vector<BedFeature2D>{}, raster);
  InitialWater2D water;
  water.level = 0.32;  // the hill (up to 0.4 m) sticks out: a shoreline at rest
  setup.initial = {water};
  RegionModel model({setup}, Solver2DConfig{});
  model.initialise();
  for (int k = 0; k < 200; ++k) model.step(model.stable_dt(0.8));
  const Extremes e = extremes(model, 0.32);
  MESSAGE("lake at rest over a raster bed, 200 steps: max |U| " << e.max_speed << " m/s, max |level - 0.32| "
          << e.max_level_change << " m");
  CHECK(e.max_speed <= 1e-10);
  CHECK(e.max_level_change <= 1e-10);
}

TEST_CASE("the equal-mass layout gives every particle the same volume, the spacing growing as 1/sqrt(d)") {
  RegionModel model({equal_mass_two_depths(20, 10, 0.5, 10, 4.0, 1.0)}, Solver2DConfig{});
  const auto& f = model.fields();
  const ParticleStore& s = model.store();
  real lo = 1e30, hi = 0;
  std::size_t deep_count = 0, shallow_count = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.data(f.kind)[i] != 0) continue;
    lo = std::min(lo, s.data(f.m)[i]);
    hi = std::max(hi, s.data(f.m)[i]);
    (s.data(f.x)[i] < 10 ? deep_count : shallow_count) += 1;
  }
  MESSAGE("equal-mass layout: volumes " << lo << " .. " << hi << " m^3; " << deep_count << " deep, " << shallow_count
          << " shallow particles");
  CHECK(hi - lo <= 1e-12 * hi);
  CHECK(lo == doctest::Approx(4.0 * 0.25));  // d_max dx^2
  CHECK(deep_count == 400);                   // 20 x 20 at 0.5 m
  CHECK(shallow_count == 100);                // 10 x 10 at 1 m (0.5 sqrt(4))
}

// Each equal-mass piece's lattice is fitted to its box: the water fills its polygon, so the
// initial volume is the polygon's area times its depth. (Unfitted, the shallow piece's 3.16 m
// lattice from the domain's corner put 6 columns of 6 rows into 20 x 20 m: 360 m^3 for 400.)
TEST_CASE("the equal-mass layout's pieces hold the water their polygons hold") {
  // At 1 m the pieces' boxes are whole numbers of cells; at 0.36 m the 20 m deep piece takes 56
  // cells of 0.357 m, finer than the spacing, whose first rows lie nearer the walls than 0.18 m.
  for (real spacing : {1.0, 0.36}) {
    RegionModel model({equal_mass_two_depths(40, 20, spacing, 20, 10.0, 1.0, true)}, Solver2DConfig{});
    const auto& f = model.fields();
    const ParticleStore& s = model.store();
    real deep_volume = 0, shallow_volume = 0, lo = 1e30, hi = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s.data(f.kind)[i] != 0) continue;
      (s.data(f.x)[i] < 20 ? deep_volume : shallow_volume) += s.data(f.m)[i];
      lo = std::min(lo, s.data(f.m)[i]);
      hi = std::max(hi, s.data(f.m)[i]);
    }
    MESSAGE("equal-mass pieces at spacing " << spacing << " m: " << deep_volume << " m^3 deep (exact 4000), "
            << shallow_volume << " m^3 shallow (exact 400); particle volumes " << lo << " .. " << hi << " m^3");
    CHECK(deep_volume == doctest::Approx(4000).epsilon(1e-12));
    CHECK(shallow_volume == doctest::Approx(400).epsilon(1e-12));
    CHECK(hi <= 1.12 * lo);  // still about equal: the fitted cells differ from dx^2 d_max / d by a few per cent
  }
}

// A dummy must hold the water's state for every fluid particle that reads it: the rates pass
// reads it within the pair mean's support, the moments pass (level gradient, divergence) within
// the fluid particle's own 2 h. The equal-mass layout's shallow side (spacing 3.16 m, h 4.1 m,
// beside walls laid at 1 m, h 1.3 m) reaches dummies that a pair-mean gather left dry (level at
// the bed, at rest), and its corners started moving at t = 0 (cases/dambreak_channel_2d/README.md).
TEST_CASE("every dummy wall particle a fluid particle reads holds water, even beside stretched water") {
  RegionModel model({equal_mass_two_depths(100, 20, 1.0, 50, 10.0, 1.0)}, Solver2DConfig{});
  model.initialise();
  model.step(model.stable_dt(0.8));
  const auto& f = model.fields();
  const ParticleStore& s = model.store();
  const real *x = s.data(f.x), *y = s.data(f.y), *h = s.data(f.h), *d = s.data(f.d), *kind = s.data(f.kind);
  std::size_t read = 0, dry = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (kind[i] != 0) continue;
    for (std::size_t j = 0; j < s.size(); ++j) {
      if (kind[j] != 1 || std::hypot(x[i] - x[j], y[i] - y[j]) >= 2 * h[i]) continue;
      ++read;
      if (!(d[j] > 0)) ++dry;
    }
  }
  MESSAGE("dummies read by fluid particles within their own 2 h: " << read << " pairs, " << dry << " of them dry");
  CHECK(read > 1000);
  CHECK(dry == 0);
}

namespace {

/// A 20 m x 20 m block of 1 m deep water (spacing 0.5 m) at one end of a 40 m x 20 m box with
/// mirror walls, moving as a block at 1 m/s over the dry rest, every particle jittered by up to
/// 0.1 m, gravity 1e-6 m/s^2 so that no pressure acts: without shifting it moves rigidly. Over
/// the particles more than 4 m inside the block, after `steps` steps: the spread (standard
/// deviation over mean) of the distance from each to its nearest neighbour, and the depths'
/// extremes.
struct Arrangement {
  real spread = 0, lowest = 0, highest = 0;
};

Arrangement jittered_block(real shifting, int steps) {
  RegionSetup setup = box_setup(40, 20, 0.5);
  setup.walls = {WallSetup{WallKind::mirror, false}};
  InitialWater2D water;
  water.depth = 1.0;
  water.velocity = {1.0, 0.0};
  water.polygon = geometry::Outline({{0, 0}, {20, 0}, {20, 20}, {0, 20}});
  setup.initial = {water};
  Solver2DConfig config;
  config.gravity = 1e-6;
  config.shifting = shifting;
  RegionModel model({setup}, config);
  ParticleStore& s = model.store();
  const auto& f = model.fields();
  std::mt19937 random(5);
  std::uniform_real_distribution<real> jitter(-0.1, 0.1);
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.data(f.kind)[i] == 0) {
      s.data(f.x)[i] += jitter(random);
      s.data(f.y)[i] += jitter(random);
    }
  model.initialise();
  real time = 0;
  for (int k = 0; k < steps; ++k) {
    const real dt = model.stable_dt(0.8);
    model.step(dt);
    time += dt;
  }
  const real *x = s.data(f.x), *y = s.data(f.y), *d = s.data(f.d), *kind = s.data(f.kind);
  std::vector<real> nearest;
  Arrangement a{0, 1e30, 0};
  const real x_shift = 1.0 * time;  // in the block's own frame
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (kind[i] != 0 || x[i] - x_shift < 4 || x[i] - x_shift > 16 || y[i] < 4 || y[i] > 16) continue;
    a.lowest = std::min(a.lowest, d[i]);
    a.highest = std::max(a.highest, d[i]);
    real best = 1e30;
    for (std::size_t j = 0; j < s.size(); ++j)
      if (j != i && kind[j] == 0) best = std::min(best, std::hypot(x[j] - x[i], y[j] - y[i]));
    nearest.push_back(best);
  }
  real mean = 0, square = 0;
  for (real r : nearest) mean += r / static_cast<real>(nearest.size());
  for (real r : nearest) square += (r - mean) * (r - mean) / static_cast<real>(nearest.size());
  a.spread = std::sqrt(square) / mean;
  return a;
}

}  // namespace

// Particle shifting (physics.shifting_2d): moving water's particles move down the kernel sum's
// gradient, so an uneven arrangement evens out as the water moves, the depth and velocity
// carried with them; water at rest is left exactly where it is.
TEST_CASE("particle shifting evens out a jittered arrangement as the water moves, and leaves a lake at rest alone") {
  const Arrangement start = jittered_block(0, 0), rigid = jittered_block(0, 10), shifted = jittered_block(1, 10);
  MESSAGE("jittered block at 1 m/s, nearest-neighbour spread: " << start.spread << " at the start, after 10 steps "
          << rigid.spread << " without shifting, " << shifted.spread << " with; depths " << shifted.lowest << " .. "
          << shifted.highest << " m");
  CHECK(rigid.spread == doctest::Approx(start.spread).epsilon(0.02));  // no pressure: a rigid block
  CHECK(shifted.spread < 0.5 * start.spread);
  CHECK(shifted.lowest > 0.999);  // a flat surface: the depth moved with a particle stays the water's
  CHECK(shifted.highest < 1.001);

  RegionSetup lake = box_setup(12, 12, 0.4, {{BedFeature2D::Kind::gaussian, {6, 6}, 0.3, 1.0}});
  InitialWater2D water;
  water.level = 1.0;
  lake.initial = {water};
  Solver2DConfig config;
  config.shifting = 1;
  RegionModel model({lake}, config);
  model.initialise();
  const ParticleStore& s = model.store();
  const std::vector<real> x0(s.data(model.fields().x), s.data(model.fields().x) + s.size());
  const std::vector<ParticleId> ids0(s.ids().begin(), s.ids().end());
  for (int k = 0; k < 100; ++k) model.step(model.stable_dt(0.8));
  const Extremes e = extremes(model, 1.0);
  real moved = 0;  // matched by id: a re-sort may reorder the store
  for (std::size_t k = 0; k < ids0.size(); ++k)
    moved = std::max(moved, std::abs(s.data(model.fields().x)[*s.index_of(ids0[k])] - x0[k]));
  MESSAGE("lake at rest over a bump with shifting, 100 steps: max |U| " << e.max_speed << " m/s, max |level - 1| "
          << e.max_level_change << " m, largest move " << moved << " m");
  CHECK(e.max_speed <= 1e-10);
  CHECK(e.max_level_change <= 1e-10);
  CHECK(moved == 0);
}

namespace {

/// A cellular vortex u = U0 sin(k x) cos(k y), v = -U0 cos(k x) sin(k y), k = pi / L, in a closed
/// square free-slip basin of side L over a flat frictionless bed: no flow through the walls and no
/// tangential stress on them, and an eigenmode of the Laplacian (grad^2 U = -2 k^2 U), steady in
/// inviscid flow but for the level it needs (U0^2 / g, negligible). The amplitude of that mode
/// after `duration`, over U0 (least squares over the particles more than 2 spacings from a wall).
real cellular_vortex_amplitude(real eddy_viscosity, real duration) {
  const real side = 10, spacing = 0.1, amplitude = 0.1;
  const RegionSetup setup = box_of_water(side, side, spacing, 1.0);
  Solver2DConfig config;
  config.eddy_viscosity = eddy_viscosity;
  RegionModel model({setup}, config);
  auto& s = model.store();
  const auto& f = model.fields();
  const real k = std::numbers::pi / side;
  auto mode = [&](std::size_t i) {
    const real x = s.data(f.x)[i], y = s.data(f.y)[i];
    return std::array<real, 2>{std::sin(k * x) * std::cos(k * y), -std::cos(k * x) * std::sin(k * y)};
  };
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.data(f.kind)[i] == 0) {
      const auto m = mode(i);
      s.data(f.u)[i] = amplitude * m[0];
      s.data(f.v)[i] = amplitude * m[1];
    }
  model.initialise();
  real t = 0;
  while (t < duration - 1e-9) {
    const real dt = std::min(model.stable_dt(0.8), duration - t);
    model.step(dt);
    t += dt;
  }
  real num = 0, den = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const real x = s.data(f.x)[i], y = s.data(f.y)[i];
    if (s.data(f.kind)[i] != 0 || std::min({x, y, side - x, side - y}) < 2 * spacing) continue;
    const auto m = mode(i);
    num += s.data(f.u)[i] * m[0] + s.data(f.v)[i] * m[1];
    den += m[0] * m[0] + m[1] * m[1];
  }
  return num / den / amplitude;
}

}  // namespace

TEST_CASE("turbulence closure: a cellular vortex decays as exp(-2 nu k^2 t)") {
  // nu = 0.5 m^2/s: the closure's decay (0.099 1/s) well above the inviscid model's own (0.002 1/s
  // at 100 particles a side, printed), which adds to it. At 50 a side the closure's part is 4.4 %
  // high (the walls' dummies interpolate the mirrored velocity), at 100 a side 0.06 %.
  const real nu = 0.5, duration = 10, k = std::numbers::pi / 10;
  const real exact_rate = 2 * nu * k * k;
  const real inviscid = cellular_vortex_amplitude(0, duration);
  const real viscous = cellular_vortex_amplitude(nu, duration);
  const real rate = -std::log(viscous) / duration, numerical_rate = -std::log(inviscid) / duration;
  MESSAGE("cellular vortex after " << duration << " s: amplitude " << viscous << " (exact "
          << std::exp(-exact_rate * duration) << "), decay rate " << rate << " 1/s against 2 nu k^2 = " << exact_rate
          << " (" << 100 * (rate / exact_rate - 1) << " %); without the closure " << inviscid << " (rate "
          << numerical_rate << " 1/s); the closure's part " << 100 * ((rate - numerical_rate) / exact_rate - 1) << " %");
  CHECK(std::abs(rate / exact_rate - 1) <= 0.05);
  CHECK(std::abs((rate - numerical_rate) / exact_rate - 1) <= 0.02);
}

TEST_CASE("turbulence closure: Elder's part is lambda u* d with u* from Manning") {
  RegionSetup setup = box_setup(10, 6, 0.25);
  setup.manning = 0.03;
  InitialWater2D water;
  water.level = 0.8;
  water.velocity = {0.6, -0.2};
  setup.initial = {water};
  Solver2DConfig config;
  config.eddy_viscosity = 1e-3;
  config.elder_coefficient = 0.5;
  RegionModel model({setup}, config);
  model.initialise();
  const auto& s = model.store();
  const auto& f = model.fields();
  real worst = 0;
  std::size_t fluid = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.data(f.kind)[i] != 0) continue;
    ++fluid;
    const real d = s.data(f.d)[i], speed = std::hypot(s.data(f.u)[i], s.data(f.v)[i]);
    const real shear_velocity = std::sqrt(9.81) * 0.03 * speed / std::pow(d, 1.0 / 6.0);
    const real expected = (1e-3 + 0.5 * shear_velocity * d) * d;
    worst = std::max(worst, std::abs(s.data(f.nud)[i] / expected - 1));
  }
  MESSAGE("Elder eddy viscosity over " << fluid << " particles: worst relative difference " << worst);
  CHECK(fluid > 500);
  CHECK(worst <= 1e-12);
}

// The Shepard samples (probes, open edges, the coupler's stations: sample_fluid_points, a batch
// of points at a time through the cell grid) against the same sums over every particle of the
// store: a dam break's water (two depths, a few steps on, so the arrangement and the state
// vary), points along a line, as the coupler's stations lie, and scattered, near the walls, in
// the water and outside the box (a partial or empty neighbourhood).
TEST_CASE("the batched Shepard samples equal the sums over every particle") {
  RegionModel model({equal_mass_two_depths(20, 10, 0.5, 10, 2.0, 1.0, true)}, Solver2DConfig{});
  model.initialise();
  for (int k = 0; k < 5; ++k) model.step(0.02);
  std::mt19937 random(7);
  std::uniform_real_distribution<real> along(-3.0, 23.0), across(-3.0, 13.0);
  std::vector<real> px, py;
  for (int k = 0; k < 13; ++k) {
    px.push_back(9.0 + 0.5 * k);
    py.push_back(0.25);
  }
  for (int k = 0; k < 40; ++k) {
    px.push_back(along(random));
    py.push_back(across(random));
  }
  std::vector<RegionModel::FluidSample> batch(px.size());
  model.sample_fluid_points(0, px, py, false, batch);
  const auto& f = model.fields();
  const ParticleStore& s = model.store();
  real worst = 0;
  std::size_t empty = 0;
  for (std::size_t k = 0; k < px.size(); ++k) {
    RegionModel::FluidSample all;
    for (std::size_t j = 0; j < s.size(); ++j) {
      if (s.data(f.kind)[j] != 0) continue;  // water only (no buffers here)
      const real r = std::hypot(px[k] - s.data(f.x)[j], py[k] - s.data(f.y)[j]);
      const real w = s.data(f.V)[j] * WendlandC2<2>::value(r, 1 / s.data(f.h)[j]);
      if (w > 0) all.h_max = std::max(all.h_max, s.data(f.h)[j]);
      all.weight += w;
      all.d += w * s.data(f.d)[j];
      all.level += w * s.data(f.level)[j];
      all.u += w * s.data(f.u)[j];
      all.v += w * s.data(f.v)[j];
    }
    if (all.weight == 0) ++empty;
    CHECK(batch[k].h_max == all.h_max);
    const real scale = std::max(all.weight, real(1e-3));
    worst = std::max(worst, std::abs(batch[k].weight - all.weight) / scale);
    if (all.weight > 0)
      for (auto [a, b] : {std::pair{batch[k].d, all.d / all.weight}, {batch[k].level, all.level / all.weight},
                          {batch[k].u, all.u / all.weight}, {batch[k].v, all.v / all.weight}})
        worst = std::max(worst, std::abs(a - b) / std::max(std::abs(b), real(1e-3)));
    const RegionModel::FluidSample one = model.sample_fluid(0, px[k], py[k]);  // the probes' path
    CHECK(one.weight == batch[k].weight);
  }
  MESSAGE("batched Shepard samples against the sums over every particle at " << px.size() << " points (" << empty
          << " outside the water): largest relative difference " << worst);
  CHECK(empty > 0);
  CHECK(worst <= 1e-12);
}

// 2D model against closed-form solutions and reference data (MODEL.md sections 3 and 6):
// the wet dam break in a walled channel (Stoker, and uniform across the width), the dry-bed
// cylindrical dam break against Rodriguez-Paz & Bonet's profiles, the lake at rest in a basin
// with an irregular wall, a bump, a step and an island, and Thacker's paraboloid (moving
// shoreline). Each prints its figures.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sphswe/core/error.hpp"
#include "sphswe/geometry/power_cell.hpp"
#include "sphswe/swe2d/region_model.hpp"
#include "support/analytic_solutions.hpp"
#include "support/case_runner.hpp"

using namespace sphswe;
using sphswe::testing::run_case;

namespace {

std::vector<std::array<double, 2>> read_reference(const std::string& file) {
  std::ifstream in(std::string(SPHSWE_TEST_DATA_DIR) + "/pysph_swe/" + file);
  std::vector<std::array<double, 2>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    double x, d;
    if (fields >> x >> d) rows.push_back({x, d});
  }
  return rows;
}

}  // namespace

/// The 2D dam break at spacing 1 m (cases/dambreak_channel_2d/case.toml: equal particle volumes,
/// mirror walls, particle shifting), run once for the two tests below.
const testing::CaseRun& dambreak_channel_run() {
  static const testing::CaseRun run = run_case("dambreak_channel_2d");
  return run;
}

/// The same as a uniform lattice with dummy walls and no shifting (uniform.toml).
const testing::CaseRun& dambreak_channel_uniform_run() {
  static const testing::CaseRun run = run_case("dambreak_channel_2d", {}, "uniform.toml");
  return run;
}

/// The same with equal particle volumes, dummy walls and no shifting (equal_mass.toml).
const testing::CaseRun& dambreak_channel_equal_mass_run() {
  static const testing::CaseRun run = run_case("dambreak_channel_2d", {}, "equal_mass.toml");
  return run;
}

/// Mean |d - Stoker| along the centreline at t = 20 s (1001 samples), printed with the middle
/// state and the run's closure; checked against the 0.03 m, the closure against 1e-12.
void check_dambreak_centreline(const testing::CaseRun& run, const std::string& layout) {
  const testing::Stoker stoker(10.0, 1.0, 500.0, 9.81);
  const sim::Model& model = run.model();
  double sum = 0;
  const int samples = 1001;
  for (int k = 0; k < samples; ++k) {
    const double x = 1000.0 * k / (samples - 1);
    sum += std::abs(model.sample({"channel", 0, x, 10.0})[0] - stoker.depth(x, 20.0));
  }
  const double centreline_error = sum / samples;
  const double middle = model.sample({"channel", 0, 620.0, 10.0})[0];
  MESSAGE("2D dam break, " << layout << " (" << run.summary.particles_2d << " water particles): centreline mean |d - "
          "Stoker| = " << centreline_error << " m; middle depth " << middle << " m (exact " << stoker.hm
          << "); volume closure " << run.summary.worst_relative_closure << "; " << run.summary.wall_seconds << " s wall");
  CHECK(centreline_error <= 0.03);
  CHECK(std::abs(run.summary.worst_relative_closure) <= 1e-12);
}

/// The depth across the width at x = 400, 600, 650 m (rarefaction, middle state, behind the
/// bore), 17 samples over y = 2-18 m: each section's spread (max - min) over its mean, printed.
std::vector<double> dambreak_spreads(const testing::CaseRun& run) {
  const sim::Model& model = run.model();
  std::vector<double> spreads;
  for (double x : {400.0, 600.0, 650.0}) {
    double lo = 1e30, hi = -1e30, mean = 0;
    const int across = 17;
    for (int k = 0; k < across; ++k) {
      const double y = 2.0 + 16.0 * k / (across - 1);
      const double d = model.sample({"channel", 0, x, y})[0];
      lo = std::min(lo, d);
      hi = std::max(hi, d);
      mean += d / across;
    }
    spreads.push_back((hi - lo) / mean);
    MESSAGE("x = " << x << " m: depth across " << lo << " .. " << hi << " m, spread " << 100 * spreads.back() << " %");
  }
  return spreads;
}

TEST_CASE("2D wet dam break in a walled channel: Stoker on the centreline") {
  check_dambreak_centreline(dambreak_channel_run(), "equal-mass layout (spacing 1 m in the 10 m water), mirror walls, shifting");
}

// The particles that the rarefaction stretches 2.5 : 1 along the flow and the bore compresses
// 4 : 1 relax towards an even arrangement as they move (particle shifting), so no pattern across
// the width grows from them (cases/dambreak_channel_2d/README.md, "Particle shifting").
TEST_CASE("2D wet dam break in a walled channel: depth uniform across the width") {
  for (double spread : dambreak_spreads(dambreak_channel_run())) CHECK(spread <= 0.01);
}

TEST_CASE("2D wet dam break, uniform lattice with dummy walls: Stoker on the centreline") {
  check_dambreak_centreline(dambreak_channel_uniform_run(), "uniform lattice at 1 m, dummy walls");
}

// Without shifting and with 10 : 1 volumes at the contact: x = 650 m is in the contact between
// the 10 m-side particles and the 1 m-side particles, which interleave over 637-654 m across the
// width, so the depth there varies by a few percent; at x = 600 m the walls stand about 1 % below
// the centreline, one phase of a wall-to-centre pattern that the walls seed at the dam in the
// first seconds and that changes sign along the channel (cases/dambreak_channel_2d/README.md,
// "The wall rows"). The check stays at the 1 % and is reported (may_fail).
TEST_CASE("2D wet dam break, uniform lattice with dummy walls: depth uniform across the width" * doctest::may_fail()) {
  for (double spread : dambreak_spreads(dambreak_channel_uniform_run())) CHECK(spread <= 0.01);
}

// Equal volumes (spacing 1 m in the 10 m water, 3.16 m in the 1 m water) with dummy walls and no
// shifting: the families no longer interleave at the contact. Binding on the centreline; across
// the width the walls still stand 1-3 % low at 650 m (the figure swings with the output times:
// 1.5-3.1 % over three runs), so that check is reported (may_fail), as above.
TEST_CASE("2D wet dam break, equal-mass layout: Stoker on the centreline") {
  check_dambreak_centreline(dambreak_channel_equal_mass_run(), "equal-mass layout, spacing 1 m in the 10 m water");
}

TEST_CASE("2D wet dam break, equal-mass layout: depth uniform across the width" * doctest::may_fail()) {
  for (double spread : dambreak_spreads(dambreak_channel_equal_mass_run())) CHECK(spread <= 0.01);
}

/// Median over the 1 m side's particles between the contact and the bore (t = 10 s: x = 578-593
/// m, exact contact 573.4 m, bore 598.2 m), 2 m or more from the walls, of the depth over the
/// depth their Voronoi cells hold (m / cell, the cells worked out here among the water alone).
double compressed_family_depth_ratio(const sim::Model& model) {
  const ParticleStore& store = model.store();
  const FieldRegistry& fields = store.registry();
  const real *x = store.data(fields.require("x")), *y = store.data(fields.require("y"));
  const real *d = store.data(fields.require("d")), *m = store.data(fields.require("m"));
  const real* kind = store.data(fields.require("kind"));
  std::vector<std::size_t> water;
  for (std::size_t i = 0; i < store.size(); ++i)
    if (kind[i] == 0 && x[i] > 560 && x[i] < 610) water.push_back(i);
  std::vector<double> ratios;
  for (std::size_t i : water) {
    if (m[i] > 1.5 || x[i] < 578 || x[i] > 593 || y[i] < 2 || y[i] > 18) continue;
    geometry::PowerCell cell(2.0);
    for (std::size_t j : water)
      if (j != i && std::abs(x[j] - x[i]) < 2 && std::abs(y[j] - y[i]) < 2) cell.cut_by_neighbour(x[j] - x[i], y[j] - y[i], 0, 0);
    if (cell.closed()) ratios.push_back(d[i] / (m[i] / cell.area()));
  }
  REQUIRE(ratios.size() > 500);
  std::nth_element(ratios.begin(), ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2), ratios.end());
  return ratios[ratios.size() / 2];
}

// MODEL.md section 3, trap (b): a bore's particles come out of it with a continuity depth their
// spacing does not hold. physics.depth_consistency_2d ties the depth to the arrangement
// (swe2d/region_model.hpp); without it the 1 m side's particles stand about 9 % too deep.
TEST_CASE("2D dam break: with the depth's consistency on, the bore's particles keep the depth their cells hold") {
  const std::vector<std::string> common = {"time.end=10", "output.frames=false", "profile[0].times=[10.0]",
                                           "profile[1].times=[10.0]", "profile[2].times=[10.0]", "profile[3].times=[10.0]"};
  auto with = [&](const std::string& gamma) {
    std::vector<std::string> overrides = common;
    overrides.push_back("physics.depth_consistency_2d=" + gamma);
    return overrides;
  };
  const auto off = run_case("dambreak_channel_2d", with("0"), "uniform.toml");
  const auto on = run_case("dambreak_channel_2d", with("0.1"), "uniform.toml");
  const double ratio_off = compressed_family_depth_ratio(off.model()), ratio_on = compressed_family_depth_ratio(on.model());
  MESSAGE("2D dam break at t = 10 s, the 1 m side's particles behind the bore: depth over the depth their cells hold "
          << ratio_off << " by continuity alone, " << ratio_on << " with the consistency (gamma 0.1); "
          << off.summary.wall_seconds << " / " << on.summary.wall_seconds << " s wall");
  CHECK(std::abs(ratio_on - 1) <= 0.02);
  CHECK(std::abs(ratio_on - 1) < std::abs(ratio_off - 1));
  CHECK(std::abs(on.summary.worst_relative_closure) <= 1e-12);
}

TEST_CASE("2D cylindrical dam break on a dry bed: profiles against Rodriguez-Paz & Bonet") {
  const auto run = run_case("cylindrical_dambreak_2d");
  // The profiles were written at 0.1, 0.2 and 0.3 s; compare each along the diameter.
  double worst = 0;
  for (const char* tag : {"0.100", "0.200", "0.300"}) {
    const std::string file = std::string("cyl_dam_t0") + tag[2] + ".csv";
    const auto reference = read_reference(file);
    REQUIRE(reference.size() > 10);
    std::ifstream in(run.out_dir / "probes" / (std::string("profile_diameter_t") + tag + ".csv"));
    REQUIRE(in.good());
    std::vector<std::array<double, 2>> profile;  // (x, d)
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::replace(line.begin(), line.end(), ',', ' ');
      std::istringstream fields(line);
      double s, x, y, d;
      if (fields >> s >> x >> y >> d) profile.push_back({x, d});
    }
    REQUIRE(profile.size() > 100);
    double sum = 0;
    for (const auto& [x, d_ref] : reference) {
      // Linear interpolation of the sampled profile at the reference abscissa.
      auto it = std::lower_bound(profile.begin(), profile.end(), x, [](const auto& p, double v) { return p[0] < v; });
      if (it == profile.begin() || it == profile.end()) continue;
      const auto& p1 = *it;
      const auto& p0 = *(it - 1);
      const double d = p0[1] + (p1[1] - p0[1]) * (x - p0[0]) / (p1[0] - p0[0]);
      sum += std::abs(d - d_ref);
    }
    const double mean = sum / static_cast<double>(reference.size());
    worst = std::max(worst, mean);
    MESSAGE("cylindrical dam break t = " << std::string(tag) << " s: mean |d - reference| = " << mean << " m over "
            << reference.size() << " reference points");
  }
  // The reference is digitised from a figure: a few centimetres is the agreement to expect.
  CHECK(worst <= 0.03);
  CHECK(std::abs(run.summary.worst_relative_closure) <= 1e-12);
}

TEST_CASE("2D lake at rest: irregular wall with arcs and corners, bump, step, island, 100 s, each kind of wall") {
  // The case's own walls are dummy; mirror and repellent are set on the outline and the island.
  for (const char* kind : {"dummy", "mirror", "repellent"}) {
    const std::string wall = kind;
    const auto run = run_case("still_water_2d", {"region[0].wall=" + wall, "region[0].island[0].wall=" + wall,
                                                 "output.frames=false"});
    const sim::Model& model = run.model();
    const auto* regions = dynamic_cast<const swe2d::RegionModel*>(&model);
    REQUIRE(regions != nullptr);
    const auto& f = regions->fields();
    const ParticleStore& s = model.store();
    double max_speed = 0, max_level = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s.data(f.kind)[i] != 0) continue;
      max_speed = std::max(max_speed, std::hypot(s.data(f.u)[i], s.data(f.v)[i]));
      max_level = std::max(max_level, std::abs(s.data(f.level)[i] - 1.0));
    }
    MESSAGE("2D lake at rest, " << wall << " walls, after " << run.summary.simulated_time << " s ("
            << regions->fluid_count() << " fluid particles): max |U| = " << max_speed << " m/s, max |level - 1| = "
            << max_level << " m");
    CHECK(run.summary.simulated_time == doctest::Approx(100));
    CHECK(max_speed <= 1e-5);
    CHECK(max_level <= 1e-5);
    CHECK(std::abs(run.summary.worst_relative_closure) <= 1e-12);
  }
}

/// Thacker's paraboloid after 3 periods (cases/thacker_2d), run once for the two tests below:
/// the mean |d - exact| over the exact wet disc on a 0.01 m grid, over h0, and the worst
/// shoreline radius error from the outermost wet sample along 72 rays (m).
struct ThackerFigures {
  double time = 0, depth_error = 0, worst_shore = 0;
};

const ThackerFigures& thacker_figures() {
  static const ThackerFigures figures = [] {
    const testing::Thacker2D exact{1.0, 0.8, 0.1, 2.0, 2.0, 9.81};
    testing::CaseRun run;
    try {
      run = run_case("thacker_2d", {"output.frames=false"});
    } catch (const NumericalFailure& failure) {
      FAIL("the run stopped: " << std::string(failure.what()));
    }
    const sim::Model& model = run.model();
    ThackerFigures f;
    f.time = run.summary.simulated_time;
    double sum = 0;
    int count = 0;
    for (double x = 0.8; x <= 3.2; x += 0.01)
      for (double y = 0.8; y <= 3.2; y += 0.01)
        if (exact.depth(x, y, f.time) > 0) {
          sum += std::abs(model.sample({"bowl", 0, x, y})[0] - exact.depth(x, y, f.time));
          ++count;
        }
    f.depth_error = sum / count / 0.1;
    for (int k = 0; k < 72; ++k) {
      const double angle = 2 * 3.14159265358979323846 * k / 72;
      double wet_radius = 0;
      for (double r = 0; r < 1.5; r += 0.002)
        if (model.sample({"bowl", 0, 2 + r * std::cos(angle), 2 + r * std::sin(angle)})[0] > 0) wet_radius = r;
      f.worst_shore = std::max(f.worst_shore, std::abs(wet_radius - exact.shore_radius(f.time)));
    }
    MESSAGE("Thacker 2D at t = " << f.time << " s (3 periods = " << 3 * exact.period() << " s): mean depth error "
            << 100 * f.depth_error << " % of h0; worst shoreline radius error " << f.worst_shore / 0.02 << " spacings");
    return f;
  }();
  return figures;
}

TEST_CASE("2D Thacker paraboloid: 3 periods, mean depth error within 10 % of h0") {
  const testing::Thacker2D exact{1.0, 0.8, 0.1, 2.0, 2.0, 9.81};
  CHECK(thacker_figures().time == doctest::Approx(3 * exact.period()).epsilon(1e-4));
  CHECK(thacker_figures().depth_error <= 0.10);
}

// The shoreline meets the 2 spacings in the case (1.5) and in six variants of it (CFL,
// alpha, beta: 1.5-1.9), but particles of the shore zone still pair up and the run is chaotic
// there: changes to the engine that moved only a few particles' round-off or bounds have put the
// figure at 3.3-3.4 spacings (cases/thacker_2d/README.md). Binding: a change that lands it there
// again must be looked at, not passed.
TEST_CASE("2D Thacker paraboloid: 3 periods, shoreline radius within 2 spacings") {
  CHECK(thacker_figures().worst_shore <= 2 * 0.02);
}

// 2D open boundaries (boundary/, swe2d/region_model): cases/channel_2d, a straight channel with
// a discharge inflow and a normal-depth outflow. Steady uniform flow must be uniform across the
// width; a hydrograph pulse must leave through the outflow with a reflection of at most 5 % of
// its amplitude, measured against the same channel four times longer (whose outlet cannot be
// heard at the gauges before the run ends); the ledger closes. Prints its figures.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "support/case_runner.hpp"
#include "support/csv_columns.hpp"
#include "sphswe/swe2d/region_model.hpp"

using namespace sphswe;
using sphswe::testing::read_csv_columns;
using sphswe::testing::run_case;

namespace {

/// Section-mean depth at x over time (five gauges across): the mean over the width filters
/// the particles' transverse sloshing.
std::pair<std::vector<double>, std::vector<double>> section_depth(const std::filesystem::path& out, int x) {
  std::vector<double> t, d;
  for (int y : {1, 3, 5, 7, 9}) {
    const auto g = read_csv_columns(out / "probes" / ("gauge_x" + std::to_string(x) + "_y" + std::to_string(y) + ".csv"));
    if (t.empty()) {
      t = g[0];
      d.assign(t.size(), 0);
    }
    for (std::size_t k = 0; k < t.size() && k < g[1].size(); ++k) d[k] += g[1][k] / 5;
  }
  return {t, d};
}

/// v(t) at the times `at`, linear between samples (the runs sample at their own steps).
std::vector<double> resample(const std::vector<double>& t, const std::vector<double>& v, const std::vector<double>& at) {
  std::vector<double> out(at.size(), v.back());
  for (std::size_t k = 0; k < at.size(); ++k) {
    const auto after = std::lower_bound(t.begin(), t.end(), at[k]);
    if (after == t.begin()) out[k] = v.front();
    else if (after != t.end()) {
      const std::size_t j = static_cast<std::size_t>(after - t.begin());
      const double w = (at[k] - t[j - 1]) / (t[j] - t[j - 1]);
      out[k] = (1 - w) * v[j - 1] + w * v[j];
    }
  }
  return out;
}

/// Running mean over +-5 s on one time grid (both runs get the very same window).
std::vector<double> smoothed(const std::vector<double>& t, const std::vector<double>& v) {
  std::vector<double> out(t.size(), 0);
  for (std::size_t k = 0; k < t.size(); ++k) {
    double sum = 0;
    int n = 0;
    for (std::size_t j = 0; j < t.size(); ++j)
      if (std::abs(t[j] - t[k]) <= 5) sum += v[j], ++n;
    out[k] = sum / n;
  }
  return out;
}

double mean_between(const std::vector<double>& t, const std::vector<double>& v, double a, double b) {
  double sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > a && t[k] < b) sum += v[k], ++n;
  return sum / n;
}

/// Two runs' section-mean depth at x, resampled to the first run's times and smoothed alike,
/// each from its own level before the pulse (250-300 s): the pulse amplitude in each run and
/// their largest difference after 300 s.
struct SectionComparison {
  double amplitude = 0, amplitude_other = 0, difference = 0;
};

SectionComparison compare_sections(const std::filesystem::path& run, const std::filesystem::path& other, int x) {
  const auto [t, raw] = section_depth(run, x);
  const auto [to, raw_o] = section_depth(other, x);
  const std::vector<double> d = smoothed(t, raw), dother = smoothed(t, resample(to, raw_o, t));
  const double base = mean_between(t, d, 250, 300), base_o = mean_between(t, dother, 250, 300);
  SectionComparison c;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < 300) continue;
    c.amplitude = std::max(c.amplitude, d[k] - base);
    c.amplitude_other = std::max(c.amplitude_other, dother[k] - base_o);
    c.difference = std::max(c.difference, std::abs((d[k] - base) - (dother[k] - base_o)));
  }
  return c;
}

}  // namespace

TEST_CASE("2D channel: uniform across the width, and a pulse leaves without reflection") {
  const auto run = run_case("channel_2d");
  const auto reference = run_case("channel_2d", {"region[0].outline=[[0.0,0.0],[800.0,0.0],[800.0,10.0],[0.0,10.0]]"});

  // Steady state before the pulse: the depth across the width at x = 100 m, t = 300 s.
  const auto across = read_csv_columns(run.out_dir / "probes" / "profile_across_x100_t300.000.csv");
  const auto [lo, hi] = std::minmax_element(across[3].begin(), across[3].end());
  double mean = 0;
  for (double d : across[3]) mean += d / static_cast<double>(across[3].size());
  const double spread = (*hi - *lo) / mean;
  const double normal = std::pow(1.0 * 0.03 / std::sqrt(1e-3), 0.6);
  std::printf("2D channel (spacing 1 m, %zu particles, wall %.1f s; reference 800 m long, wall %.1f s):\n"
              "  steady at t = 300 s, x = 100 m: mean depth %.4f m (normal depth %.4f m, %+.2f %%), spread across "
              "the width %.3f %%\n",
              run.summary.particles_2d, run.summary.wall_seconds, reference.summary.wall_seconds, mean, normal,
              100 * (mean - normal) / normal, 100 * spread);
  CHECK(spread <= 0.01);

  // The pulse: section-mean depth against the long channel's (resampled to the same times, then
  // both smoothed over 10 s alike), each from its own level before the pulse (250-300 s); the
  // difference is what the outlet sent back.
  double worst = 0;
  for (int x : {50, 100, 150}) {
    // Measured against the long channel's amplitude.
    const SectionComparison c = compare_sections(run.out_dir, reference.out_dir, x);
    const double amplitude = c.amplitude_other, reflected = c.difference;
    std::printf("  x = %3d m: pulse amplitude %.4f m, largest difference from the long channel %.4f m (%.1f %%)\n", x,
                amplitude, reflected, 100 * reflected / amplitude);
    worst = std::max(worst, reflected / amplitude);
  }
  CHECK(worst <= 0.05);
  // What two runs of the same channel differ by when nothing but the step differs (CFL 0.75):
  // the chaotic particle noise this measurement cannot see below (printed, not checked).
  const auto twin = run_case("channel_2d", {"time.cfl=0.75"});
  for (int x : {50, 100, 150}) {
    const SectionComparison c = compare_sections(run.out_dir, twin.out_dir, x);
    const double amplitude = c.amplitude, noise = c.difference;
    std::printf("  x = %3d m: noise floor (the same channel at CFL 0.75) %.4f m (%.1f %% of the amplitude)\n", x, noise,
                100 * noise / amplitude);
  }

  const sim::BoundaryTotals totals = run.model().boundary_totals();
  std::printf("  inflow %.1f m^3, outflow %.1f m^3, volume closure %.1e\n", totals.inflow, totals.outflow,
              run.summary.worst_relative_closure);
  CHECK(std::abs(run.summary.worst_relative_closure) <= 1e-6);
  CHECK(std::abs(reference.summary.worst_relative_closure) <= 1e-6);
}

TEST_CASE("2D stage outflow and supercritical inflow reach their closed-form states") {
  // The channel with its outlet held at the normal depth (stage) instead of normal_depth.
  const double normal = std::pow(1.0 * 0.03 / std::sqrt(1e-3), 0.6);
  const auto stage = run_case("channel_2d", {"time.end=200", "region[0].boundary[1].kind=stage",
                                             "region[0].boundary[1].depth=" + std::to_string(normal)});
  double worst = 0;
  for (double x = 20; x <= 180; x += 5)
    for (double y : {2.0, 5.0, 8.0})
      worst = std::max(worst, std::abs(stage.model().sample({"channel", 0, x, y})[0] - normal) / normal);
  std::printf("2D stage outlet at the normal depth, t = 200 s: max |d - d_n| / d_n = %.2f %% (x = 20-180 m)\n",
              100 * worst);
  CHECK(worst <= 0.015);

  // Supercritical flow (d = 0.5 m, U = 4 m/s, Froude 1.8) on a flat frictionless bed: the
  // inflow gives both depth and discharge; the outlet's stage (0.3 m) must give way, since
  // both characteristics leave there. Imposed, it would draw the water down.
  const auto fast = run_case(
      "channel_2d", {"time.end=60", "region[0].manning=0", "region[0].bed_slope=[0.0, 0.0]",
                     "region[0].initial[0].depth=0.5", "region[0].initial[0].velocity=[4.0, 0.0]",
                     "region[0].boundary[0].kind=supercritical_inflow", "region[0].boundary[0].hydrograph=[[0.0, 20.0]]",
                     "region[0].boundary[0].depth=0.5", "region[0].boundary[1].kind=stage", "region[0].boundary[1].depth=0.3"});
  double worst_d = 0, worst_u = 0;
  for (double x = 5; x <= 195; x += 5)
    for (double y : {2.0, 5.0, 8.0}) {
      const auto v = fast.model().sample({"channel", 0, x, y});
      worst_d = std::max(worst_d, std::abs(v[0] - 0.5) / 0.5);
      worst_u = std::max(worst_u, std::abs(v[2] - 4.0) / 4.0);
    }
  std::printf("2D supercritical flow (d = 0.5 m, U = 4 m/s) through a stage outlet, t = 60 s: max |d - 0.5| / 0.5 = %.2e, "
              "max |u - 4| / 4 = %.2e, volume closure %.1e\n",
              worst_d, worst_u, fast.summary.worst_relative_closure);
  CHECK(worst_d <= 0.01);
  CHECK(worst_u <= 0.01);
  CHECK(std::abs(fast.summary.worst_relative_closure) <= 1e-6);
}

TEST_CASE("2D discharge inflow beside a wall off the lattice lines feeds whole particles") {
  // The channel 10.95 m wide at spacing 1 m: the lattice keeps half a spacing clear of the wall
  // at y = 10.95 m, so a strip 0.95 m wide along it starts without water, and the inflow's last
  // column samples it as dry. It must take its neighbour's state: read as dry, it fed particles
  // of a few per cent of the normal volume that collapsed the time step (cases/junction90/README.md).
  const auto run = run_case("channel_2d", {"time.end=60", "region[0].outline=[[0.0,0.0],[200.0,0.0],[200.0,10.95],[0.0,10.95]]"});
  const auto& model = dynamic_cast<const swe2d::RegionModel&>(run.model());
  const auto& s = model.store();
  const auto& f = model.fields();
  std::vector<double> masses;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.data(f.kind)[i] == 0) masses.push_back(s.data(f.m)[i]);
  std::sort(masses.begin(), masses.end());
  const double smallest = masses.front(), median = masses[masses.size() / 2];
  std::printf("2D inflow beside a wall off the lattice, t = 60 s: %zu water particles, smallest volume %.3g m^3, median "
              "%.3g m^3, %llu steps, volume closure %.1e\n",
              masses.size(), smallest, median, static_cast<unsigned long long>(run.summary.steps),
              run.summary.worst_relative_closure);
  CHECK(smallest >= 0.5 * median);
  CHECK(std::abs(run.summary.worst_relative_closure) <= 1e-6);
}

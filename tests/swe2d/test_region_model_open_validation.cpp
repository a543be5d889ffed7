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
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/case_runner.hpp"

using namespace sphswe;
using sphswe::testing::run_case;

namespace {

std::vector<std::vector<double>> read_columns(const std::filesystem::path& file) {
  std::ifstream in(file);
  REQUIRE_MESSAGE(in, "cannot read " << file.string());
  std::vector<std::vector<double>> columns;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream row(line);
    std::string cell;
    for (std::size_t c = 0; std::getline(row, cell, ','); ++c) {
      if (columns.size() <= c) columns.emplace_back();
      columns[c].push_back(std::stod(cell));
    }
  }
  return columns;
}

/// Section-mean depth at x over time (five gauges across), smoothed over 10 s: the mean over
/// the width filters the particles' transverse sloshing.
std::pair<std::vector<double>, std::vector<double>> section_depth(const std::filesystem::path& out, int x) {
  std::vector<double> t, d;
  for (int y : {1, 3, 5, 7, 9}) {
    const auto g = read_columns(out / "probes" / ("gauge_x" + std::to_string(x) + "_y" + std::to_string(y) + ".csv"));
    if (t.empty()) {
      t = g[0];
      d.assign(t.size(), 0);
    }
    for (std::size_t k = 0; k < t.size() && k < g[1].size(); ++k) d[k] += g[1][k] / 5;
  }
  std::vector<double> smooth(t.size(), 0);
  for (std::size_t k = 0; k < t.size(); ++k) {
    double sum = 0;
    int n = 0;
    for (std::size_t j = 0; j < t.size(); ++j)
      if (std::abs(t[j] - t[k]) <= 5) sum += d[j], ++n;
    smooth[k] = sum / n;
  }
  return {t, smooth};
}

double mean_between(const std::vector<double>& t, const std::vector<double>& v, double a, double b) {
  double sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > a && t[k] < b) sum += v[k], ++n;
  return sum / n;
}

}  // namespace

TEST_CASE("2D channel: uniform across the width, and a pulse leaves without reflection") {
  const auto run = run_case("channel_2d");
  const auto reference = run_case("channel_2d", {"region[0].outline=[[0.0,0.0],[800.0,0.0],[800.0,10.0],[0.0,10.0]]"});

  // Steady state before the pulse: the depth across the width at x = 100 m, t = 300 s.
  const auto across = read_columns(run.out_dir / "probes" / "profile_across_x100_t300.000.csv");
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

  // The pulse: section-mean depth against the long channel's, each from its own level before
  // the pulse (250-300 s); the difference is what the outlet sent back.
  double worst = 0;
  for (int x : {50, 100, 150}) {
    const auto [t, d] = section_depth(run.out_dir, x);
    const auto [tr, dr] = section_depth(reference.out_dir, x);
    const double base = mean_between(t, d, 250, 300), base_r = mean_between(tr, dr, 250, 300);
    double amplitude = 0, reflected = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] < 300) continue;
      // The reference at the same time (the runs sample at their own steps).
      const auto after = std::lower_bound(tr.begin(), tr.end(), t[k]);
      if (after == tr.begin() || after == tr.end()) continue;
      const std::size_t j = static_cast<std::size_t>(after - tr.begin());
      const double w = (t[k] - tr[j - 1]) / (tr[j] - tr[j - 1]);
      const double r = (1 - w) * dr[j - 1] + w * dr[j] - base_r;
      amplitude = std::max(amplitude, r);
      reflected = std::max(reflected, std::abs((d[k] - base) - r));
    }
    std::printf("  x = %3d m: pulse amplitude %.4f m, largest difference from the long channel %.4f m (%.1f %%)\n", x,
                amplitude, reflected, 100 * reflected / amplitude);
    worst = std::max(worst, reflected / amplitude);
  }
  CHECK(worst <= 0.05);

  const sim::BoundaryTotals totals = run.model().boundary_totals();
  std::printf("  inflow %.1f m^3, outflow %.1f m^3, volume closure %.1e\n", totals.inflow, totals.outflow,
              run.summary.worst_relative_closure);
  CHECK(std::abs(run.summary.worst_relative_closure) <= 1e-6);
  CHECK(std::abs(reference.summary.worst_relative_closure) <= 1e-6);
}

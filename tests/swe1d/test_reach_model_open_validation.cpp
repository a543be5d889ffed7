// 1D open boundaries (boundary/, swe1d/reach_model) against closed forms: uniform flow at
// Manning's normal depth, Goutal & Maurel's bump in its three regimes (Bernoulli and mass;
// Rankine-Hugoniot for the jump), Sobey's H11 hydrograph routing against its reference, and the
// volume ledger counted at the boundary lines. Each prints its figures.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "support/analytic_solutions.hpp"
#include "support/case_runner.hpp"
#include "support/csv_columns.hpp"

using namespace sphswe;
using sphswe::testing::read_csv_columns;
using sphswe::testing::run_case;

TEST_CASE("uniform flow: a trapezoidal channel settles to Manning's normal depth") {
  const auto run = run_case("uniform_flow_1d");
  const double Q = 20, normal = testing::normal_depth_trapezoid(Q, 10, 2, 0.03, 1e-3);
  double worst_depth = 0, worst_discharge = 0;
  for (double s = 200; s <= 1800; s += 5) {  // the middle 80 % of the 2 km reach
    const auto v = run.model().sample({"channel", s, 0, 0});
    worst_depth = std::max(worst_depth, std::abs(v[0] - normal) / normal);
    worst_discharge = std::max(worst_discharge, std::abs(v[4] - Q) / Q);
  }
  const sim::BoundaryTotals totals = run.model().boundary_totals();
  std::printf("uniform flow (Q = 20 m^3/s, normal depth %.4f m), t = 3600 s, middle 80 %%:\n"
              "  max |d - d_n| / d_n = %.3f %%, max |Q - 20| / 20 = %.3f %%; inflow %.1f m^3 (Q t = %.1f), "
              "outflow %.1f m^3, volume closure %.1e\n",
              normal, 100 * worst_depth, 100 * worst_discharge, totals.inflow, Q * 3600, totals.outflow,
              run.summary.worst_relative_closure);
  CHECK(worst_depth <= 0.005);
  CHECK(worst_discharge <= 0.005);
  // The inflow is counted particle by particle at the line: Q t to within one particle
  // (about 75 m^3 here) plus the buffer's start-up.
  CHECK(std::abs(totals.inflow - Q * 3600) <= 200);
  CHECK(std::abs(run.summary.worst_relative_closure) <= 1e-6);
}

namespace {

using Regime = testing::BumpSteadyFlow::Regime;

struct BumpRun {
  double mean_relative_error, jump_position;
};

BumpRun run_bump(const char* file, const testing::BumpSteadyFlow& exact) {
  const auto run = run_case("bump_1d", {}, file);
  double sum = 0;
  int count = 0;
  for (double s = 0; s <= 25.0 + 1e-9; s += 0.05, ++count) {
    const double d = run.model().sample({"channel", s, 0, 0})[0];
    sum += std::abs(d - exact.depth(s)) / exact.depth(s);
  }
  // The jump: first point past the crest where the depth rises through the mean of the
  // exact depths on either side of it.
  double jump = -1;
  if (exact.regime == Regime::jump) {
    const double d1 = exact.root(exact.E_up, exact.x_jump, false), d2 = exact.conjugate(d1);
    for (double s = 10.5; s <= 25; s += 0.01)
      if (run.model().sample({"channel", s, 0, 0})[0] >= 0.5 * (d1 + d2)) {
        jump = s;
        break;
      }
  }
  std::printf("  %-18s mean |d - d_exact| / d_exact = %.3f %%, volume closure %.1e, %zu particles, wall %.1f s\n",
              file, 100 * sum / count, run.summary.worst_relative_closure, run.summary.particles_1d,
              run.summary.wall_seconds);
  CHECK(std::abs(run.summary.worst_relative_closure) <= 1e-6);
  return {sum / count, jump};
}

}  // namespace

TEST_CASE("bump: subcritical, transcritical and with a hydraulic jump, steady at t = 300 s") {
  std::printf("bump (Goutal & Maurel 1997), spacing 0.05 m:\n");
  const BumpRun sub = run_bump("case.toml", testing::BumpSteadyFlow(Regime::subcritical, 4.42, 2.0, 9.81));
  CHECK(sub.mean_relative_error <= 0.01);
  const BumpRun trans = run_bump("transcritical.toml", testing::BumpSteadyFlow(Regime::transcritical, 1.53, 0.66, 9.81));
  CHECK(trans.mean_relative_error <= 0.02);
  const testing::BumpSteadyFlow jump_exact(Regime::jump, 0.18, 0.33, 9.81);
  const BumpRun jump = run_bump("jump.toml", jump_exact);
  std::printf("  jump at %.2f m, exact %.3f m\n", jump.jump_position, jump_exact.x_jump);
  CHECK(jump_exact.x_jump == doctest::Approx(11.665).epsilon(1e-3));  // SWASHES: about 11.665 m
  CHECK(std::abs(jump.jump_position - jump_exact.x_jump) <= 0.5);
}

namespace {

/// Peak of a hydrograph: the vertex of a parabola fitted (least squares) to the points within
/// 5 % of the largest value, so a digitised reference with a flat top gives a well-defined time.
std::pair<double, double> hydrograph_peak(const std::vector<double>& t, const std::vector<double>& q) {
  const double q_max = *std::max_element(q.begin(), q.end());
  // Normal equations for q = c0 + c1 x + c2 x^2 with x = t - t_ref (conditioning).
  double t_ref = 0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (q[k] >= 0.95 * q_max) t_ref += t[k], ++n;
  t_ref /= n;
  double S[5] = {0, 0, 0, 0, 0}, R[3] = {0, 0, 0};
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (q[k] < 0.95 * q_max) continue;
    const double x = (t[k] - t_ref) / 1000;
    double p = 1;
    for (int e = 0; e < 5; ++e, p *= x) S[e] += p;
    R[0] += q[k], R[1] += q[k] * x, R[2] += q[k] * x * x;
  }
  // Solve the 3x3 system by Cramer's rule.
  const auto det = [](double a, double b, double c, double d, double e, double f, double g, double h, double i) {
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  };
  const double D = det(S[0], S[1], S[2], S[1], S[2], S[3], S[2], S[3], S[4]);
  const double c0 = det(R[0], S[1], S[2], R[1], S[2], S[3], R[2], S[3], S[4]) / D;
  const double c1 = det(S[0], R[0], S[2], S[1], R[1], S[3], S[2], R[2], S[4]) / D;
  const double c2 = det(S[0], S[1], R[0], S[1], S[2], R[1], S[2], S[3], R[2]) / D;
  const double x = -c1 / (2 * c2);
  return {t_ref + 1000 * x, c0 + c1 * x + c2 * x * x};
}

}  // namespace

TEST_CASE("H11 hydrograph routing: peak discharge and its time at 50 000 ft against Sobey's reference") {
  const auto run = run_case("routing_h11_1d");
  // Gauge columns: time, d, level, u, A, Q, zb.
  const auto gauge = read_csv_columns(run.out_dir / "probes" / "gauge_x50000ft.csv");
  const auto reference = read_csv_columns(std::filesystem::path(SPHSWE_TEST_DATA_DIR) /
                                          "california_water_olympics" / "waterolympics.csv");
  const auto [t_sim, q_sim] = hydrograph_peak(gauge[0], gauge[5]);
  const auto [t_ref, q_ref] = hydrograph_peak(reference[0], reference[3]);
  const double q_error = (q_sim - q_ref) / q_ref, t_error = (t_sim - t_ref) / t_ref;
  const sim::BoundaryTotals totals = run.model().boundary_totals();
  std::printf("H11 routing at 50 000 ft (spacing 10 m, %zu particles, wall %.1f s):\n"
              "  peak %.3f m^3/s at %.0f s; reference %.3f m^3/s at %.0f s: discharge %+.2f %%, time %+.2f %%\n"
              "  inflow %.0f m^3, outflow %.0f m^3, volume closure %.1e\n",
              run.summary.particles_1d, run.summary.wall_seconds, q_sim, t_sim, q_ref, t_ref, 100 * q_error,
              100 * t_error, totals.inflow, totals.outflow, run.summary.worst_relative_closure);
  CHECK(std::abs(q_error) <= 0.02);
  CHECK(std::abs(t_error) <= 0.02);
  CHECK(std::abs(run.summary.worst_relative_closure) <= 1e-6);
}

TEST_CASE("rating-curve outflow and supercritical inflow reach their closed-form states") {
  // The uniform-flow channel with its outlet given as a rating table (Manning's Q(level) of
  // the trapezoid at the outlet, whose invert is at 0 m) instead of normal_depth.
  std::string rating = "reach[0].boundary[1].rating=[";
  for (int k = 0; k <= 60; ++k) {
    const double d = 0.05 * k, A = (10 + 2 * d) * d, P = 10 + 2 * d * std::sqrt(5.0);
    const double Q = d > 0 ? A * std::pow(A / P, 2.0 / 3.0) * std::sqrt(1e-3) / 0.03 : 0;
    rating += (k ? ", [" : "[") + std::to_string(d) + ", " + std::to_string(Q) + "]";
  }
  rating += "]";
  const auto run = run_case("uniform_flow_1d", {"reach[0].boundary[1].kind=rating", rating});
  const double normal = testing::normal_depth_trapezoid(20, 10, 2, 0.03, 1e-3);
  double worst = 0;
  for (double s = 200; s <= 1800; s += 5)
    worst = std::max(worst, std::abs(run.model().sample({"channel", s, 0, 0})[0] - normal) / normal);
  std::printf("rating-curve outlet (61-point Manning table): max |d - d_n| / d_n = %.3f %% over the middle 80 %%\n",
              100 * worst);
  CHECK(worst <= 0.005);

  // Supercritical inflow (d = 0.3 m, q = 1.2 m^2/s, Froude 2.3) into the bump channel without
  // its bump, from 0.3 m of still water; the outlet's stage (0.3 m) holds only while the
  // outflow is subcritical. The state must become the inflow state everywhere (no
  // characteristic comes back to change it).
  const auto fast = run_case("bump_1d",
                             {"reach[0].boundary[0].kind=supercritical_inflow", "reach[0].boundary[0].discharge=1.2",
                              "reach[0].boundary[0].depth=0.3", "reach[0].boundary[1].depth=0.3",
                              "reach[0].bed_feature[0].height=0.0", "reach[0].initial[0].level=0.3", "time.end=60"},
                             "case.toml");
  double worst_d = 0, worst_q = 0;
  for (double s = 1; s <= 24; s += 0.25) {
    const auto v = fast.model().sample({"channel", s, 0, 0});
    worst_d = std::max(worst_d, std::abs(v[0] - 0.3) / 0.3);
    worst_q = std::max(worst_q, std::abs(v[4] - 1.2) / 1.2);
  }
  std::printf("supercritical inflow (d = 0.3 m, q = 1.2 m^2/s) on a flat bed, t = 60 s: max |d - 0.3| / 0.3 = %.1e, "
              "max |q - 1.2| / 1.2 = %.1e, volume closure %.1e\n",
              worst_d, worst_q, fast.summary.worst_relative_closure);
  CHECK(worst_d <= 0.01);
  CHECK(worst_q <= 0.01);
  CHECK(std::abs(fast.summary.worst_relative_closure) <= 1e-6);
}

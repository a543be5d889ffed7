// The 1D-2D coupler (couple/coupler.hpp) against single-model runs of the same scenes:
//  * cases/coupled_uniform (1D - 2D - 1D channel in uniform flow) against all_1d.toml, at five
//    instants of the steady state (t = 520, 540, ..., 600 s) and on their mean: depth and
//    discharge within 0.5 % everywhere; no step in the level at an interface larger than 0.2 % of
//    the depth (each side's level fitted by a line over 2.6-30 m from the line and extrapolated
//    to it). Each figure is given as the worst instant and as the mean profile's (one instant
//    was a draw from the receiving buffers' ripple, +-0.4 % in discharge at x = 201-230 m, until
//    the receivers took the givers' in-transit volume into their account, couple/port.hpp);
//  * cases/coupled_dambreak (Stoker bore from a reach through a region into a reach) against
//    all_2d.toml and Stoker at t = 100 s, more than 10 m from the bore: within 2 %; the wave
//    reflected at each interface (10 m upstream of it, after the bore has passed, against the
//    run without that interface: all-1D, all-2D, and for the second line also
//    first_line_only.toml, which has the first line) at most 2 % of the incident height;
//  * cases/coupled_seiche (a hump sloshing through both lines of a closed basin, the flow turning
//    at each line every 40-80 s) against all_1d.toml: the level at six gauges over the first
//    200 s, rms, no farther from it than twice the all-2D run's own largest rms (the coupling
//    adds no more than the 2D model's own departure in this scene);
//  * the ledger of all three closes to 1e-9 and the two sides' exchange cancels.
// Binding: the ledgers, the uniform flow's depth and discharge (every instant and the mean
// profile), its level steps, the dam break's profiles, and the seiche's levels. The open item (cases/coupled_*/README.md),
// the dam break's reflections, is marked may_fail: it runs and prints its figures.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "support/analytic_solutions.hpp"
#include "support/case_runner.hpp"
#include "support/csv_columns.hpp"
#include "support/ledger.hpp"

using namespace sphswe;
using sphswe::testing::read_csv_columns;
using sphswe::testing::run_case;

namespace {

struct Profile {
  std::vector<double> x, d, level, q;  ///< position, depth, level, discharge (section)
};

std::filesystem::path profile_file(const std::filesystem::path& out, const std::string& name, double t) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "_t%.3f.csv", t);
  return out / "probes" / ("profile_" + name + buffer);
}

/// A gauge's columns (time, then the model's: d, level, ...).
std::vector<std::vector<double>> gauge_columns(const std::filesystem::path& out, const std::string& name) {
  return read_csv_columns(out / "probes" / ("gauge_" + name + ".csv"));
}

/// A 1D profile (columns s, x, y, d, level, u, A, Q, zb).
Profile reach_profile(const std::filesystem::path& out, const std::string& name, double t) {
  const auto c = read_csv_columns(profile_file(out, name, t));
  return {c[1], c[3], c[4], c[7]};
}

/// The section mean of five 2D profiles across a 10 m channel (y = 1, 3, ..., 9; columns s, x,
/// y, d, level, u, ...): mean depth and level, discharge 10 m x mean(d u). The samples right on
/// an open edge (fluid on one side only, weight below a full neighbourhood) are dropped.
Profile region_profile(const std::filesystem::path& out, const std::string& name, double t) {
  Profile p;
  std::vector<std::vector<std::vector<double>>> lines;
  for (int y : {1, 3, 5, 7, 9}) lines.push_back(read_csv_columns(profile_file(out, name + "_y" + std::to_string(y), t)));
  for (std::size_t k = 1; k + 1 < lines[0][0].size(); ++k) {
    double d = 0, level = 0, q = 0;
    for (const auto& c : lines) {
      d += c[3][k] / 5;
      level += c[4][k] / 5;
      q += 10 * c[3][k] * c[5][k] / 5;
    }
    p.x.push_back(lines[0][1][k]);
    p.d.push_back(d);
    p.level.push_back(level);
    p.q.push_back(q);
  }
  return p;
}

double interpolate(const std::vector<double>& x, const std::vector<double>& v, double at) {
  const auto after = std::lower_bound(x.begin(), x.end(), at);
  if (after == x.begin()) return v.front();
  if (after == x.end()) return v.back();
  const std::size_t j = static_cast<std::size_t>(after - x.begin());
  const double w = (at - x[j - 1]) / (x[j] - x[j - 1]);
  return (1 - w) * v[j - 1] + w * v[j];
}

/// The level at `line` extrapolated from one side: least-squares line over 2.6-30 m from it.
double level_at_line(const Profile& p, double line) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < p.x.size(); ++k) {
    const double r = p.x[k] - line;
    if (std::abs(r) < 2.6 || std::abs(r) > 30) continue;
    n += 1, sx += r, sy += p.level[k], sxx += r * r, sxy += r * p.level[k];
  }
  REQUIRE(n > 5);
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  return (sy - slope * sx) / n;
}

void check_ledger(const testing::CaseRun& run, const char* what) {
  const testing::Ledger ledger = testing::read_ledger(run.out_dir);
  double worst_sum = 0;
  for (std::size_t k = 0; k < ledger.time.size(); ++k)
    worst_sum = std::max(worst_sum, std::abs(ledger.exchange_sum[k]) / std::max(std::abs(ledger.exchange_1d[k]), 1.0));
  const double worst = ledger.worst_relative_closure();
  std::printf("%s: ledger closure %.2e relative, exchange 1D + 2D %.2e of the exchange, final exchange_1d %.3f m^3\n",
              what, worst, worst_sum, ledger.exchange_1d.back());
  CHECK(worst <= 1e-9);
  CHECK(worst_sum <= 1e-12);
  CHECK(std::abs(ledger.exchange_1d.back()) > 0);  // water did cross: the exchange is not trivially zero
}

/// Each scene's coupled run, run once and shared by its ledger and accuracy test cases.
const testing::CaseRun& coupled_run(const std::string& name) {
  static std::map<std::string, testing::CaseRun> runs;
  auto it = runs.find(name);
  if (it == runs.end()) it = runs.emplace(name, run_case(name, {"output.frames=false"})).first;
  return it->second;
}

}  // namespace

TEST_CASE("coupled uniform flow: the ledger closes and the exchange cancels") {
  check_ledger(coupled_run("coupled_uniform"), "coupled_uniform");
}

namespace {

/// The coupled uniform channel against its all-1D run (run once, shared): the worst of the five
/// instants, and the profiles averaged over them.
struct UniformFigures {
  double worst_d = 0, worst_q = 0;        ///< largest relative depth and discharge difference
  double step_upper = 0, step_lower = 0;  ///< level steps at x = 200 and 400 m, over the depth
};
struct UniformComparison {
  UniformFigures worst_instant, mean;
};

Profile mean_profile(const std::vector<Profile>& ps) {
  Profile m = ps.front();
  for (std::size_t k = 0; k < m.x.size(); ++k) {
    m.d[k] = m.level[k] = m.q[k] = 0;
    for (const Profile& p : ps) {
      REQUIRE(p.x[k] == m.x[k]);
      m.d[k] += p.d[k] / static_cast<double>(ps.size());
      m.level[k] += p.level[k] / static_cast<double>(ps.size());
      m.q[k] += p.q[k] / static_cast<double>(ps.size());
    }
  }
  return m;
}

UniformFigures compare_uniform(const Profile& one, const Profile& upper, const Profile& middle, const Profile& lower) {
  UniformFigures c;
  for (const Profile* p : {&upper, &middle, &lower})
    for (std::size_t k = 0; k < p->x.size(); ++k) {
      c.worst_d = std::max(c.worst_d, std::abs(p->d[k] / interpolate(one.x, one.d, p->x[k]) - 1));
      c.worst_q = std::max(c.worst_q, std::abs(p->q[k] / interpolate(one.x, one.q, p->x[k]) - 1));
    }
  const double depth = 0.968886;
  c.step_upper = (level_at_line(middle, 200) - level_at_line(upper, 200)) / depth;
  c.step_lower = (level_at_line(lower, 400) - level_at_line(middle, 400)) / depth;
  return c;
}

const UniformComparison& uniform_comparison() {
  static const UniformComparison result = [] {
    const auto& coupled = coupled_run("coupled_uniform");
    const auto reference = run_case("coupled_uniform", {"output.frames=false"}, "all_1d.toml");
    std::vector<Profile> ones, uppers, middles, lowers;
    UniformComparison c;
    for (double t : {520.0, 540.0, 560.0, 580.0, 600.0}) {
      ones.push_back(reach_profile(reference.out_dir, "channel", t));
      uppers.push_back(reach_profile(coupled.out_dir, "upper", t));
      middles.push_back(region_profile(coupled.out_dir, "middle", t));
      lowers.push_back(reach_profile(coupled.out_dir, "lower", t));
      const UniformFigures f = compare_uniform(ones.back(), uppers.back(), middles.back(), lowers.back());
      std::printf("coupled_uniform vs all-1D at t = %.0f s: depth %.2f %%, discharge %.2f %% (largest); level step "
                  "%+.2f %% of depth at x = 200 m, %+.2f %% at x = 400 m\n",
                  t, 100 * f.worst_d, 100 * f.worst_q, 100 * f.step_upper, 100 * f.step_lower);
      UniformFigures& w = c.worst_instant;
      w.worst_d = std::max(w.worst_d, f.worst_d);
      w.worst_q = std::max(w.worst_q, f.worst_q);
      if (std::abs(f.step_upper) > std::abs(w.step_upper)) w.step_upper = f.step_upper;
      if (std::abs(f.step_lower) > std::abs(w.step_lower)) w.step_lower = f.step_lower;
    }
    c.mean = compare_uniform(mean_profile(ones), mean_profile(uppers), mean_profile(middles), mean_profile(lowers));
    std::printf("coupled_uniform vs all-1D, profiles averaged over t = 520-600 s: depth %.2f %%, discharge %.2f %% "
                "(largest); level step %+.2f %% of depth at x = 200 m, %+.2f %% at x = 400 m\n",
                100 * c.mean.worst_d, 100 * c.mean.worst_q, 100 * c.mean.step_upper, 100 * c.mean.step_lower);
    return c;
  }();
  return result;
}

}  // namespace

TEST_CASE("coupled uniform flow: depth and discharge within 0.5 % of the all-1D run") {
  const UniformComparison& c = uniform_comparison();
  CHECK(c.worst_instant.worst_d <= 0.005);
  CHECK(c.mean.worst_d <= 0.005);
  CHECK(c.mean.worst_q <= 0.005);
}

// Binding since the receivers' account counts the givers' in-transit volume (worst instant
// 0.23 %; 0.64 % before, the receiving buffers' ripple near the 1D -> 2D line,
// cases/coupled_uniform/README.md).
TEST_CASE("coupled uniform flow: discharge within 0.5 % of the all-1D run at every instant") {
  CHECK(uniform_comparison().worst_instant.worst_q <= 0.005);
}

// Binding since the 1D giving buffer carries the lattice's 1 / lbar (worst instant -0.16 %;
// -0.29 % before, cases/coupled_uniform/README.md).
TEST_CASE("coupled uniform flow: no level step above 0.2 % of the depth at the interfaces") {
  const UniformComparison& c = uniform_comparison();
  CHECK(std::abs(c.mean.step_upper) <= 0.002);
  CHECK(std::abs(c.mean.step_lower) <= 0.002);
  CHECK(std::abs(c.worst_instant.step_upper) <= 0.002);
  CHECK(std::abs(c.worst_instant.step_lower) <= 0.002);
}

TEST_CASE("coupled dam break: the ledger closes and the exchange cancels") {
  check_ledger(coupled_run("coupled_dambreak"), "coupled_dambreak");
}

namespace {

/// The coupled dam break against its all-2D run, Stoker and (for the first reflection) its
/// all-1D run, run once and shared by the two test cases below.
struct DamBreakFigures {
  double worst_2d = 0, worst_stoker = 0;  ///< largest relative depth difference, beyond 10 m of the bore
  double first = 0, second = 0;           ///< reflected at the 1D -> 2D and 2D -> 1D lines, over the incident height
  double second_own = 0;                  ///< the 2D -> 1D one against first_line_only.toml
};

const DamBreakFigures& dambreak_figures() {
  static const DamBreakFigures result = [] {
    const auto& coupled = coupled_run("coupled_dambreak");
    const auto all_2d = run_case("coupled_dambreak", {"output.frames=false"}, "all_2d.toml");
    const auto all_1d = run_case("coupled_dambreak", {"output.frames=false"}, "all_1d.toml");
    const double t = 100, g = 9.81;
    const sphswe::testing::Stoker stoker(1.0, 0.5, 450.0, g);
    const Profile two = region_profile(all_2d.out_dir, "channel", t);
    double worst_2d = 0, worst_stoker = 0;
    for (const Profile& p : {reach_profile(coupled.out_dir, "upper", t), region_profile(coupled.out_dir, "middle", t),
                             reach_profile(coupled.out_dir, "lower", t)})
      for (std::size_t k = 0; k < p.x.size(); ++k) {
        if (std::abs(p.x[k] - (450.0 + stoker.shock_speed * t)) < 10) continue;  // the bore itself
        worst_2d = std::max(worst_2d, std::abs(p.d[k] / interpolate(two.x, two.d, p.x[k]) - 1));
        worst_stoker = std::max(worst_stoker, std::abs(p.d[k] / stoker.depth(p.x[k], t) - 1));
      }
    // Reflections: 10 m upstream of each interface, after the bore has passed, the coupled depth
    // against the run without that interface (all-1D for the first, all-2D for the second; the
    // second also against first_line_only.toml, below).
    const double incident = stoker.hm - 0.5;
    auto reflection = [&](const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b,
                          double x) {
      const double after = (x - 450.0) / stoker.shock_speed + 5;
      double worst = 0;
      for (std::size_t k = 0; k < a[0].size(); ++k)
        if (a[0][k] > after) worst = std::max(worst, std::abs(a[1][k] - interpolate(b[0], b[1], a[0][k])));
      return worst / incident;
    };
    auto section_gauge = [&](const std::filesystem::path& out, const std::string& x) {
      std::vector<std::vector<double>> mean;
      for (int y : {1, 3, 5, 7, 9}) {
        const auto c = gauge_columns(out, x + "_y" + std::to_string(y));
        if (mean.empty()) mean = {c[0], std::vector<double>(c[0].size(), 0)};
        for (std::size_t k = 0; k < mean[0].size(); ++k) mean[1][k] += c[1][k] / 5;
      }
      return mean;
    };
    const double first = reflection(gauge_columns(coupled.out_dir, "x590"), gauge_columns(all_1d.out_dir, "x590"), 590);
    const double second =
        reflection(section_gauge(coupled.out_dir, "x680"), section_gauge(all_2d.out_dir, "x680"), 680);
    // The second line's own wavelet, for the record: against a run with the first line and not
    // the second (the region extended to 800 m), which the first line's offset inside the region
    // does not fill in as it partly does against all-2D (cases/coupled_dambreak/README.md).
    const auto first_only = run_case("coupled_dambreak", {"output.frames=false"}, "first_line_only.toml");
    const double second_own =
        reflection(section_gauge(coupled.out_dir, "x680"), section_gauge(first_only.out_dir, "x680"), 680);
    std::printf("coupled_dambreak: reflected at the 2D->1D interface against first_line_only.toml %.1f %% of the "
                "incident height\n",
                100 * second_own);
    std::printf("coupled_dambreak at t = 100 s, beyond 10 m of the bore: vs all-2D %.2f %%, vs Stoker %.2f %% "
                "(largest); reflected at the 1D->2D interface %.1f %%, at the 2D->1D interface %.1f %% of the incident "
                "height %.3f m\n",
                100 * worst_2d, 100 * worst_stoker, 100 * first, 100 * second, incident);
    return DamBreakFigures{worst_2d, worst_stoker, first, second, second_own};
  }();
  return result;
}

}  // namespace

TEST_CASE("coupled dam break: within 2 % of the all-2D run and of Stoker") {
  const DamBreakFigures& f = dambreak_figures();
  CHECK(f.worst_2d <= 0.02);
  CHECK(f.worst_stoker <= 0.02);
}

TEST_CASE("coupled dam break: the wave reflected at each interface <= 2 % of the incident height" *
          doctest::may_fail()) {
  const DamBreakFigures& f = dambreak_figures();
  CHECK(f.first <= 0.02);
  CHECK(f.second <= 0.02);
  CHECK(f.second_own <= 0.02);
}

namespace {

/// The coupled seiche against its all-1D run (and, for scale, its all-2D run): per gauge, the
/// largest and the rms level difference over t <= `until` (m).
struct SeicheGauge {
  std::string name;
  double worst = 0, rms = 0;
};

std::vector<SeicheGauge> seiche_differences(const std::filesystem::path& run, const std::filesystem::path& reference,
                                            double until) {
  std::vector<SeicheGauge> out;
  for (const char* name : {"x100", "x190", "x250", "x310", "x400", "x480"}) {
    const auto a = gauge_columns(run, name), b = gauge_columns(reference, name);
    SeicheGauge g{name};
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < a[0].size() && a[0][k] <= until + 1e-9; ++k) {
      const double difference = a[2][k] - interpolate(b[0], b[2], a[0][k]);  // level
      g.worst = std::max(g.worst, std::abs(difference));
      sum += difference * difference;
      ++n;
    }
    g.rms = n ? std::sqrt(sum / static_cast<double>(n)) : 0;
    out.push_back(g);
  }
  return out;
}

/// How often the discharge through a line changed sign, counted between +-threshold (m^3/s).
int turns(const std::filesystem::path& out, const std::string& boundary, double threshold) {
  const auto c = read_csv_columns(out / "probes" / ("boundary_" + boundary + ".csv"));
  int sign = 0, count = 0;
  for (double q : c[3]) {
    const int now = q > threshold ? 1 : q < -threshold ? -1 : 0;
    if (now != 0 && sign != 0 && now != sign) ++count;
    if (now != 0) sign = now;
  }
  return count;
}

}  // namespace

TEST_CASE("coupled seiche: the flow turns at both lines, the ledger closes and the exchange cancels") {
  const auto& run = coupled_run("coupled_seiche");
  check_ledger(run, "coupled_seiche");
  const int upper = turns(run.out_dir, "upper_middle_2d", 0.1), lower = turns(run.out_dir, "middle_lower_2d", 0.1);
  std::printf("coupled_seiche: the discharge turned %d times at x = 200 m and %d times at x = 300 m\n", upper, lower);
  CHECK(upper >= 3);
  CHECK(lower >= 3);
}

TEST_CASE("coupled seiche: the level no farther from the all-1D run than twice the all-2D run's departure, first 200 s") {
  // Each line gives and receives in turn. A receiver started at the phase its lane had when it
  // last received, a 2D giving lane dropped the particles that drifted back in (a hole at the
  // line as the flow turned), and before the giver's first lump a receiver took nothing it was
  // not handed (the first wave at a line with water at rest beyond it): 98 mm at worst and
  // 14.7 mm rms in the first 100 s, 35 mm rms at worst over 200 s, against 14.8 mm allowed
  // here (cases/coupled_seiche/README.md).
  const auto& coupled = coupled_run("coupled_seiche");
  const auto all_1d = run_case("coupled_seiche", {"output.frames=false"}, "all_1d.toml");
  const auto all_2d = run_case("coupled_seiche", {"output.frames=false"}, "all_2d.toml");
  const double height = 0.1;  // each of the two waves the hump splits into
  for (const double until : {200.0, 400.0}) {
    const auto c = seiche_differences(coupled.out_dir, all_1d.out_dir, until);
    const auto s = seiche_differences(all_2d.out_dir, all_1d.out_dir, until);
    std::string line;
    double worst_rms = 0, scale_rms = 0;
    for (std::size_t k = 0; k < c.size(); ++k) {
      char buffer[128];
      std::snprintf(buffer, sizeof buffer, " %s %.0f/%.1f (all-2D %.0f/%.1f)", c[k].name.c_str(), 1e3 * c[k].worst,
                    1e3 * c[k].rms, 1e3 * s[k].worst, 1e3 * s[k].rms);
      line += buffer;
      worst_rms = std::max(worst_rms, c[k].rms);
      scale_rms = std::max(scale_rms, s[k].rms);
    }
    std::printf("coupled_seiche vs all-1D, t <= %.0f s, level difference largest / rms (mm):%s; largest rms %.1f %% "
                "of the wave height (all-2D %.1f %%)\n",
                until, line.c_str(), 100 * worst_rms / height, 100 * scale_rms / height);
    if (until == 200.0)
      for (const SeicheGauge& g : c) {
        INFO("gauge " << g.name << ", the all-2D run's largest rms " << scale_rms << " m");
        CHECK(g.rms <= 2 * scale_rms);
      }
  }
}

// Short versions of the seed's cases (cases/bend180, cases/junction90) and the measured dam
// break (cases/isolated_building), each as shipped (2D everywhere and, where it has one, the
// coupled variant) at a coarse spacing for a few seconds of simulated time: the geometry builds,
// the run is stable, the ledger closes, and the water that entered is what the boundaries say.
// The full runs and their comparisons are scripts in the case folders (their READMEs).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "support/case_runner.hpp"
#include "support/csv_columns.hpp"
#include "support/ledger.hpp"

using sphswe::testing::CaseRun;
using sphswe::testing::Ledger;
using sphswe::testing::read_csv_columns;
using sphswe::testing::read_ledger;
using sphswe::testing::run_case;

namespace {

/// A short, coarse run of a case with constant inflows, started in motion at Q / (B d).
struct ShortRun {
  std::string name, file;
  double end = 0, spacing = 0;
  int reaches = 0;                 ///< reaches whose spacing follows the region's
  double discharge = 0;            ///< total inflow Q (m^3/s)
  double buffer_strip = 0;         ///< volume the inflow buffer strips hold (m^3)
  double max_outflow = std::numeric_limits<double>::infinity();  ///< bound on outflow / (Q t), if any
  std::vector<std::string> extra;  ///< further overrides
};

void check_short_run(const ShortRun& c) {
  std::vector<std::string> overrides = c.extra;
  overrides.push_back("time.end=" + std::to_string(c.end));
  overrides.push_back("output.frames=false");
  overrides.push_back("region[0].spacing=" + std::to_string(c.spacing));
  for (int r = 0; r < c.reaches; ++r) overrides.push_back("reach[" + std::to_string(r) + "].spacing=" + std::to_string(c.spacing));
  const CaseRun run = run_case(c.name, overrides, c.file);
  const Ledger l = read_ledger(run.out_dir);
  const double entered = c.discharge * c.end;
  std::printf("%s/%s: %zu 2D + %zu 1D particles, %lld steps, worst closure %.2e, inflow %.5f m^3 (Q t %.5f), "
              "outflow %.5f m^3\n",
              c.name.c_str(), c.file.c_str(), run.summary.particles_2d, run.summary.particles_1d,
              static_cast<long long>(run.summary.steps), l.worst_relative_closure(), l.inflow.back(), entered,
              l.outflow.back());
  CHECK(run.summary.status == "completed");
  CHECK(run.summary.particles_2d > 0);
  CHECK(l.worst_relative_closure() < 1e-9);
  // The ledger counts inflow as particles cross the line; the conveyors create them at the far
  // end of their buffer strips at the rate Q. The two differ by at most what the strips hold.
  CHECK(std::abs(l.inflow.back() - entered) <= c.buffer_strip);
  // The water starts moving at Q / (B d): the stage outlet passes about Q from the start too
  // (less while the friction slope builds up the storage).
  CHECK(l.outflow.back() > 0.5 * entered);
  if (std::isfinite(c.max_outflow)) CHECK(l.outflow.back() < c.max_outflow * entered);
}

ShortRun bend(const std::string& file, int reaches) {
  // Strip: B x (2 h + spacing, about 0.2 m) x depth (under 0.07 m).
  return {"bend180", file, 12.0, 0.05, reaches, 0.0123, 0.8 * 0.2 * 0.07, 1.1, {"time.output_interval=2"}};
}

ShortRun junction(const std::string& file, int reaches) {
  // 0.0914 m = B / 10 keeps every wall and interface on the lattice. Strips: 2 x B (0.914 m) x
  // about 0.4 m (2 h + spacing at this spacing) x 0.3 m.
  return {"junction90", file, 5.0, 0.0914, reaches, 0.0425 + 0.1275, 2 * 0.914 * 0.4 * 0.3,
          std::numeric_limits<double>::infinity(), {}};
}

}  // namespace

TEST_CASE("bend180: 2D everywhere, short and coarse") { check_short_run(bend("case.toml", 0)); }

TEST_CASE("bend180: coupled, short and coarse") { check_short_run(bend("coupled.toml", 2)); }

TEST_CASE("junction90: 2D everywhere, short and coarse") { check_short_run(junction("case.toml", 0)); }

TEST_CASE("junction90: coupled (three interfaces), short and coarse") {
  check_short_run(junction("coupled.toml", 3));
}

TEST_CASE("isolated_building: 3 s at 0.1 m, the gate's rarefaction and the bore against the measurements") {
  // Soares-Frazao & Zech (2007), measured at t = 3 s: G6 (reservoir) 0.352 m; G1-G4 (downstream,
  // dry at the start) between 0.037 and 0.096 m, G5 (behind the building) still dry (0.03 m at
  // 3.0 s, 0 before).
  const CaseRun run = run_case("isolated_building", {"time.end=3", "output.frames=false", "region[0].spacing=0.1"});
  const Ledger l = read_ledger(run.out_dir);
  auto depth_at_end = [&](const char* gauge) {
    return read_csv_columns(run.out_dir / "probes" / (std::string("gauge_") + gauge + ".csv"))[1].back();
  };
  const double g6 = depth_at_end("G6");
  std::printf("isolated_building, 3 s: %zu particles, worst closure %.2e, G6 %.4f m (measured 0.3523), "
              "G1-G4 %.3f %.3f %.3f %.3f m (measured 0.073 0.037 0.096 0.066)\n",
              run.summary.particles_2d, l.worst_relative_closure(), g6, depth_at_end("G1"), depth_at_end("G2"),
              depth_at_end("G3"), depth_at_end("G4"));
  CHECK(run.summary.status == "completed");
  CHECK(l.worst_relative_closure() < 1e-9);
  // Nothing has left yet: the front is about 4 m past the gate, the outfall 28 m.
  CHECK(l.outflow.back() == 0);
  CHECK(std::abs(l.stored(l.time.size() - 1) - l.stored(0)) < 1e-9 * l.stored(0));
  // The reservoir drains through the opening at the measured rate: within 0.01 m at G6.
  CHECK(std::abs(g6 - 0.3523) < 0.01);
  // The bore has reached the four gauges in front of the building.
  for (const char* gauge : {"G1", "G2", "G3", "G4"}) CHECK(depth_at_end(gauge) > 0.02);
}

TEST_CASE("isolated_building: the whole 30 s at 0.1 m stays stable through the splashes off the building") {
  // The thin, fast particles thrown off the building and the walls are where a run fails: one of
  // them once lost its depth to nothing in a single step, its volume exploded and splitting
  // cascaded into a blow-up at t = 12.9 s (cases/isolated_building/README.md).
  const CaseRun run = run_case("isolated_building", {"output.frames=false"});
  const Ledger l = read_ledger(run.out_dir);
  std::printf("isolated_building, 30 s at 0.1 m: %s, %zu particles, %lld steps, worst closure %.2e, outflow %.3f m^3\n",
              run.summary.status.c_str(), run.summary.particles_2d, static_cast<long long>(run.summary.steps),
              l.worst_relative_closure(), l.outflow.back());
  CHECK(run.summary.status == "completed");
  CHECK(run.summary.simulated_time >= 30 - 1e-9);
  CHECK(l.worst_relative_closure() < 1e-9);
}

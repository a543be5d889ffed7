// The 1D-2D coupler's cost (couple/coupler.hpp), on the scene of cases/coupled_uniform: a
// 600 m channel, 1D - 2D - 1D, and the same scene as one 2D region (all_2d.toml) and as one
// reach (all_1d.toml). Each iteration runs the case for 60 s of simulated time through the
// step graph (Simulation::run, frames off).
//  * BM_case/<variant>: wall time per run; counters particle-steps/s (water particles) and,
//    for the coupled case, coupler_share = the couple node's time over all stage time, from
//    the stage graph's own clocks (StageGraph::stage_seconds).
// Compare BM_case/coupled with BM_case/all_2d: the coupled run should cost no more than the
// all-2D run divided by the ratio of their 2D particle counts (issue: 1D-2D coupler).
//  * BM_cost_ratio: that comparison made in pairs, a coupled run and an all-2D run back to back
//    in each iteration, counter cost_ratio = the median over the iterations of coupled wall time
//    / (all-2D wall time / the ratio of their water particles in 2D); at most 1 meets the issue.
//    On a machine whose speed drifts by tens of per cent over minutes (this one's shared host),
//    separate BM_case figures taken a minute apart moved the ratio by as much; a pair's two
//    runs see about the same machine.
// The label names the xsimd architecture.
#include <benchmark/benchmark.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>
#include <unistd.h>

#include "sphswe/io/case_file.hpp"
#include "sphswe/sim/case_schema.hpp"
#include "sphswe/sim/simulation.hpp"
#include "sphswe/simd/batch.hpp"

using namespace sphswe;

namespace {

/// One quiet run to the case's end into `out`.
sim::RunSummary run_once(sim::Simulation& simulation, const std::filesystem::path& out) {
  sim::RunOptions options;
  options.out_dir = out;
  options.quiet = true;
  return simulation.run(options);
}

sim::RunSummary run_once(const io::CaseFile& loaded, const std::filesystem::path& out) {
  sim::Simulation simulation(loaded);
  return run_once(simulation, out);
}

void BM_case(benchmark::State& state, const std::string& file) {
  const auto path = std::filesystem::path(SPHSWE_SOURCE_DIR) / "cases" / "coupled_uniform" / file;
  const io::CaseFile loaded =
      io::load_case(path, sim::case_schema(), {"time.end=60", "output.frames=false", "time.output_interval=60"});
  const auto out = std::filesystem::temp_directory_path() / ("sphswe_bench_coupler_" + std::to_string(::getpid()));
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(0)));
  double particle_steps = 0, coupler = 0, total = 0;
  for (auto _ : state) {
    sim::Simulation simulation(loaded);
    const sim::RunSummary summary = run_once(simulation, out);
    particle_steps += static_cast<double>(summary.steps) * static_cast<double>(summary.particles_1d + summary.particles_2d);
    for (const auto& [name, seconds] : simulation.stage_seconds()) {
      total += seconds;
      if (name.rfind("couple", 0) == 0) coupler += seconds;  // couple_mid, couple_end
    }
  }
  std::filesystem::remove_all(out);
  state.counters["particle_steps_per_s"] = benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
  if (coupler > 0) state.counters["coupler_share"] = coupler / total;
  state.SetLabel(simd_arch_name());
}


void BM_cost_ratio(benchmark::State& state) {
  const auto folder = std::filesystem::path(SPHSWE_SOURCE_DIR) / "cases" / "coupled_uniform";
  const std::vector<std::string> overrides{"time.end=60", "output.frames=false", "time.output_interval=60"};
  const io::CaseFile coupled = io::load_case(folder / "case.toml", sim::case_schema(), overrides);
  const io::CaseFile all_2d = io::load_case(folder / "all_2d.toml", sim::case_schema(), overrides);
  const auto out = std::filesystem::temp_directory_path() / ("sphswe_bench_cost_" + std::to_string(::getpid()));
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(0)));
  std::vector<double> ratios;
  double particle_ratio = 0;
  for (auto _ : state) {
    const sim::RunSummary a = run_once(coupled, out), b = run_once(all_2d, out);
    particle_ratio = static_cast<double>(b.particles_2d) / static_cast<double>(a.particles_2d);
    ratios.push_back(a.wall_seconds / (b.wall_seconds / particle_ratio));
  }
  std::filesystem::remove_all(out);
  std::sort(ratios.begin(), ratios.end());
  state.counters["cost_ratio"] = ratios[ratios.size() / 2];
  state.counters["cost_ratio_min"] = ratios.front();
  state.counters["cost_ratio_max"] = ratios.back();
  state.counters["particle_ratio_2d"] = particle_ratio;
  state.SetLabel(simd_arch_name());
}

}  // namespace

BENCHMARK(BM_cost_ratio)->Arg(1)->Arg(2)->Iterations(7)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_case, coupled, std::string("case.toml"))->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_case, all_2d, std::string("all_2d.toml"))->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_case, all_1d, std::string("all_1d.toml"))->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();

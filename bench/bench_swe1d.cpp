// A full 1D step (neighbour update, predictor, rates, corrector, rates) on a closed
// rectangular reach carrying a dam-break wave, N = 1e3 .. 1e6 particles, on 1 and 2 threads.
// BM_step_1d_manning: the same reach with Manning n = 0.03, as rivers have, so the friction's
// power in the predictor and corrector is timed too (BM_step_1d's bed is frictionless).
// Counter: particle-steps/s (and ns per particle-step).
#include <benchmark/benchmark.h>

#include <tbb/global_control.h>

#include <memory>

#include "bench_support.hpp"
#include "sphswe/swe1d/reach_model.hpp"

using namespace sphswe;

namespace {

std::unique_ptr<swe1d::ReachModel> make_reach(std::size_t particles, real manning = 0) {
  const real spacing = 0.5;
  const real length = spacing * static_cast<real>(particles);
  std::vector<swe1d::StationSeries::Station> stations{{0.0, swe1d::CrossSection::rectangular(1.0), 0.0}};
  auto reach = std::make_shared<swe1d::Reach>("channel", std::vector<std::array<real, 2>>{{0, 0}, {length, 0}},
                                              swe1d::StationSeries(stations, 40.0), std::vector<swe1d::BedFeature>{});
  swe1d::ReachSetup setup;
  setup.reach = reach;
  setup.spacing = spacing;
  setup.manning = manning;
  setup.equal_mass = false;  // uniform spacing: exactly `particles` particles
  swe1d::InitialPiece deep, shallow;
  deep.from = 0;
  deep.to = 0.5 * length;
  deep.depth = 10.0;
  shallow.from = 0.5 * length;
  shallow.to = length;
  shallow.depth = 1.0;
  setup.initial = {deep, shallow};
  return std::make_unique<swe1d::ReachModel>(std::vector<swe1d::ReachSetup>{setup}, swe1d::Solver1DConfig{});
}

}  // namespace

static void step_1d(benchmark::State& state, real manning) {
  const auto particles = static_cast<std::size_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  // The wave under way, and started again every 200 steps (untimed): the cost of a step
  // follows the state (a rarefaction stretches h, and the cells with it), so without the
  // restart the figure depended on how many iterations the benchmark chose to run.
  constexpr int steps_per_start = 200;
  auto start = [&] {
    auto fresh = make_reach(particles, manning);
    fresh->initialise();
    for (int k = 0; k < 5; ++k) fresh->step(fresh->stable_dt(0.8));
    return fresh;
  };
  auto model = start();
  int steps_since_start = 0;
  std::size_t particle_steps = 0;
  for (auto _ : state) {
    if (steps_since_start == steps_per_start) {
      state.PauseTiming();
      model = start();
      steps_since_start = 0;
      state.ResumeTiming();
    }
    model->step(model->stable_dt(0.8));
    particle_steps += model->store().size();
    ++steps_since_start;
  }
  state.counters["particle-steps/s"] = benchmark::Counter(static_cast<double>(particle_steps), benchmark::Counter::kIsRate);
  state.counters["ns/particle-step"] = benchmark::Counter(static_cast<double>(particle_steps) * 1e-9,
                                                          benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["threads"] = threads;
  bench::add_arch_label(state);
}

static void BM_step_1d(benchmark::State& state) { step_1d(state, 0); }
static void BM_step_1d_manning(benchmark::State& state) { step_1d(state, 0.03); }
BENCHMARK(BM_step_1d)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {1, 2}})
    ->ArgNames({"particles", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK(BM_step_1d_manning)
    ->ArgsProduct({{1000, 10000, 100000}, {1, 2}})
    ->ArgNames({"particles", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();

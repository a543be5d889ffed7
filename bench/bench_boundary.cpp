// The open-boundary characteristic solves (boundary/characteristic.hpp) a 1D open end does once
// per step: a discharge inflow (w(d) - Q / A(d) = R+) and a rating outflow (Manning's normal
// depth: critical depth, then the subcritical root), on a trapezoidal section, where w(d) is a
// quadrature, and on a rectangle. Counters: solves/s and ns/solve. Every root is found to
// 1e-13 relative, so the count of w(d) evaluations per solve is what these measure.
#include <benchmark/benchmark.h>

#include <cmath>

#include "bench_support.hpp"
#include "sphswe/boundary/characteristic.hpp"
#include "sphswe/simd/batch.hpp"

using namespace sphswe;

namespace {

constexpr real g = 9.81;

boundary::Section trapezoid() {  // bottom 4 m, side slopes 1:2
  return {[](real d) { return (4 + 2 * d) * d; }, [](real d) { return 4 + 4 * d; },
          [](real d) { return (4 + 2 * d) * d / (4 + 2 * d * std::sqrt(5.0)); }};
}

boundary::Section section_of(int kind) { return kind == 0 ? boundary::Section::wide(4) : trapezoid(); }

void BM_inflow_with_discharge(benchmark::State& state) {
  const boundary::Section section = section_of(static_cast<int>(state.range(0)));
  real depth = 1.0, sum = 0;
  for (auto _ : state) {
    // The interior wobbles a little from step to step, as it does in a run.
    depth = depth > 1.05 ? 0.95 : depth + 1e-3;
    const real r_plus = boundary::outgoing_invariant(section, {depth, -0.3}, g);
    sum += boundary::inflow_with_discharge(section, 1.2 * section.area(1.0) * 0.3, r_plus, g).depth;
  }
  benchmark::DoNotOptimize(sum);
  state.counters["solves_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["ns/solve"] = bench::ns_per_item(1);
  state.SetLabel(state.range(0) == 0 ? "rectangle" : "trapezoid");
}

void BM_outflow_with_rating(benchmark::State& state) {
  const boundary::Section section = section_of(static_cast<int>(state.range(0)));
  const auto manning = [&section](real d) {  // normal depth at slope 1e-3, n = 0.03
    const real A = section.area(d);
    return A * std::pow(section.hydraulic_radius(d), 2.0 / 3.0) * std::sqrt(1e-3) / 0.03;
  };
  real depth = 1.0, sum = 0;
  for (auto _ : state) {
    depth = depth > 1.05 ? 0.95 : depth + 1e-3;
    const real r_plus = boundary::outgoing_invariant(section, {depth, 0.6}, g);
    sum += boundary::outflow_with_rating(section, manning, r_plus, g).depth;
  }
  benchmark::DoNotOptimize(sum);
  state.counters["solves_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["ns/solve"] = bench::ns_per_item(1);
  state.SetLabel(state.range(0) == 0 ? "rectangle" : "trapezoid");
}

}  // namespace

BENCHMARK(BM_inflow_with_discharge)->ArgName("trapezoid")->Arg(0)->Arg(1);
BENCHMARK(BM_outflow_with_rating)->ArgName("trapezoid")->Arg(0)->Arg(1);

BENCHMARK_MAIN();

// Geometry queries on the hot path of a 2D step:
//  - BM_domain_contains: Domain::contains over the water particles of Rozovskii's bend
//    (cases/bend180: two arcs, six segments; lattice at 0.025 m, jittered by 0.2 dx), the test
//    RegionModel::reflect_at_walls makes for every particle twice a step (ns/particle).
//  - BM_domain_build: building that Domain (edge index and side raster), paid once per region.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench_support.hpp"
#include "sphswe/geometry/domain.hpp"

using namespace sphswe;
using geometry::Domain;
using geometry::Outline;
using geometry::Point;

namespace {

Domain bend_domain() {
  // cases/bend180/case.toml: edge 1 the outer arc (ccw), edge 5 the inner arc (cw), centre (0, 0).
  return Domain(Outline({{-6.0, -1.2}, {0.0, -1.2}, {0.0, 1.2}, {-3.0, 1.2}, {-3.0, 0.4}, {0.0, 0.4}, {0.0, -0.4}, {-6.0, -0.4}},
                        {{1, {0, 0}, true}, {5, {0, 0}, false}}));
}

}  // namespace

static void BM_domain_contains(benchmark::State& state) {
  const Domain domain = bend_domain();
  const real dx = 0.025;
  std::vector<Point> points = domain.lattice_points(dx, {0, 0});
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<real> jitter(-0.2 * dx, 0.2 * dx);
  for (Point& p : points) p = {p[0] + jitter(rng), p[1] + jitter(rng)};
  std::size_t inside = 0;
  for (auto _ : state) {
    inside = 0;
    for (const Point& p : points) inside += domain.contains(p);
    benchmark::DoNotOptimize(inside);
  }
  state.counters["particles"] = double(points.size());
  state.counters["inside"] = double(inside);
  state.counters["ns/particle"] = bench::ns_per_item(points.size());
  state.counters["particles/s"] = benchmark::Counter(double(points.size()) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_domain_contains)->Unit(benchmark::kMillisecond);

static void BM_domain_build(benchmark::State& state) {
  for (auto _ : state) {
    const Domain domain = bend_domain();
    benchmark::DoNotOptimize(&domain);
  }
}
BENCHMARK(BM_domain_build)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

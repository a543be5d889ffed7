// Geometry queries on the hot path of a 2D step:
//  - BM_domain_contains: Domain::contains over the water particles of Rozovskii's bend
//    (cases/bend180: two arcs, six segments; lattice at 0.025 m, jittered by 0.2 dx), the test
//    RegionModel::reflect_at_walls makes for every particle twice a step (ns/particle).
//  - BM_domain_contains_in_step: the same queries as a step makes them, in the store's order
//    (cells of 2.75 h in Morton order, as the neighbour search sorts) and after a stream through
//    64 MB has evicted the caches, as a step's passes over the fields and this host's other
//    tenants (its L3 is shared) leave them: in a run the raster's lines miss on nearly every
//    query, which the cache-hot loop above does not show.
//  - BM_domain_build: building that Domain (edge index and side raster), paid once per region.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "bench_support.hpp"
#include "sphswe/geometry/domain.hpp"
#include "sphswe/neighbour/morton.hpp"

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

constexpr real bend_dx = 0.025;

/// The bend's water particles: its lattice at bend_dx, jittered by 0.2 dx (fixed seed).
std::vector<Point> bend_points(const Domain& domain, std::mt19937_64& rng) {
  std::vector<Point> points = domain.lattice_points(bend_dx, {0, 0});
  std::uniform_real_distribution<real> jitter(-0.2 * bend_dx, 0.2 * bend_dx);
  for (Point& p : points) p = {p[0] + jitter(rng), p[1] + jitter(rng)};
  return points;
}

void set_query_counters(benchmark::State& state, std::size_t points, std::size_t inside) {
  state.counters["particles"] = double(points);
  state.counters["inside"] = double(inside);
  state.counters["ns/particle"] = bench::ns_per_item(points);
  state.counters["particles/s"] = benchmark::Counter(double(points) * state.iterations(), benchmark::Counter::kIsRate);
}

}  // namespace

static void BM_domain_contains(benchmark::State& state) {
  const Domain domain = bend_domain();
  std::mt19937_64 rng(1);
  const std::vector<Point> points = bend_points(domain, rng);
  std::size_t inside = 0;
  for (auto _ : state) {
    inside = 0;
    for (const Point& p : points) inside += domain.contains(p);
    benchmark::DoNotOptimize(inside);
  }
  set_query_counters(state, points.size(), inside);
}
BENCHMARK(BM_domain_contains)->Unit(benchmark::kMillisecond);

static void BM_domain_contains_in_step(benchmark::State& state) {
  const Domain domain = bend_domain();
  const real cell = 2.75 * 1.3 * bend_dx;
  std::mt19937_64 rng(1);
  std::vector<Point> points = bend_points(domain, rng);
  const auto key = [&](const Point& p) {
    return morton_encode(std::uint32_t((p[0] + 10) / cell), std::uint32_t((p[1] + 10) / cell));
  };
  std::shuffle(points.begin(), points.end(), rng);  // within a cell: no order
  std::stable_sort(points.begin(), points.end(), [&](const Point& a, const Point& b) { return key(a) < key(b); });
  std::vector<real> fields(std::size_t(1) << 23, 1.0);  // 64 MB, past the L3 this host shares with others
  std::size_t inside = 0;
  real sink = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (real& f : fields) f += 1;
    sink += fields[state.iterations() % fields.size()];
    state.ResumeTiming();
    inside = 0;
    for (const Point& p : points) inside += domain.contains(p);
    benchmark::DoNotOptimize(inside);
  }
  benchmark::DoNotOptimize(sink);
  set_query_counters(state, points.size(), inside);
}
BENCHMARK(BM_domain_contains_in_step)->Unit(benchmark::kMillisecond);

static void BM_domain_build(benchmark::State& state) {
  for (auto _ : state) {
    const Domain domain = bend_domain();
    benchmark::DoNotOptimize(&domain);
  }
}
BENCHMARK(BM_domain_build)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

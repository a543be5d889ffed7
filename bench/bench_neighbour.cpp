// Neighbour search costs:
//  - BM_bin_sort_permute: binning + radix sort + permutation of a 2D store with 12 double
//    fields (x, y, h, m + 8 payload), N = 1e4 .. 1e6, from random memory order (ns/particle).
//  - BM_resort_nearly_sorted: the same on an already sorted store after small motion (the
//    usual re-sort in a run).
//  - BM_traverse_*: a kernel sum over all candidate pairs, through the sorted contiguous
//    ranges (scalar and SIMD) against the same cells visited in the original shuffled
//    memory order (pairs/s).
#include <benchmark/benchmark.h>

#include <tbb/global_control.h>

#include "bench_support.hpp"
#include "sphswe/neighbour/neighbour_search.hpp"
#include "sphswe/neighbour/traversal.hpp"
#include "sphswe/sph/kernel_sum.hpp"

using namespace sphswe;

static void BM_bin_sort_permute(benchmark::State& state) {
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const ParticleStore original = bench::make_lattice_2d(n, 8);
  ParticleStore store = original;
  // One search object for all iterations, as in a run: its buffers are warm after the first.
  NeighbourSearch search(2, SortPolicy{100, 0.2, 1.0});
  for (auto _ : state) {
    state.PauseTiming();
    store = original;  // back to random memory order (page faults stay outside the timing)
    search.request_resort();
    state.ResumeTiming();
    search.update(store, 0, 1, 2);
    benchmark::DoNotOptimize(store.data(0));
  }
  state.counters["fields"] = static_cast<double>(original.registry().size());
  state.counters["ns/particle"] = bench::ns_per_item(n);
  state.counters["particles/s"] = benchmark::Counter(static_cast<double>(n) * state.iterations(), benchmark::Counter::kIsRate);
  bench::add_arch_label(state);
}
BENCHMARK(BM_bin_sort_permute)->RangeMultiplier(10)->Range(10000, 1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_resort_nearly_sorted(benchmark::State& state) {
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  ParticleStore store = bench::make_lattice_2d(n, 8);
  NeighbourSearch search(2, SortPolicy{100, 0.2, 1.0});
  search.update(store, 0, 1, 2);
  for (auto _ : state) {
    search.request_resort();
    search.update(store, 0, 1, 2);
    benchmark::DoNotOptimize(store.data(0));
  }
  state.counters["ns/particle"] = bench::ns_per_item(n);
  bench::add_arch_label(state);
}
BENCHMARK(BM_resort_nearly_sorted)->RangeMultiplier(10)->Range(10000, 1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

namespace {
std::size_t count_candidate_pairs(const CellGrid& grid) {
  std::size_t pairs = 0;
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    std::size_t candidates = 0;
    for (const IndexRange& r : grid.neighbour_ranges(c)) candidates += r.size();
    pairs += candidates * grid.cell(c).size();
  }
  return pairs;
}
}  // namespace

template <class T>
static void BM_traverse_sorted(benchmark::State& state) {
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  ParticleStore store = bench::make_lattice_2d(n, 0);
  NeighbourSearch search(2, SortPolicy{100, 0.2, 1.0});
  search.update(store, 0, 1, 2);
  const KernelSumInputs in{store.data(0), store.data(1), store.data(3), store.data(2)};
  std::vector<real> out(n);
  for (auto _ : state) {
    parallel_for_particles(search.grid(), [&](ParticleIndex i, std::span<const IndexRange> c) {
      out[i] = kernel_sum<2, T>(i, c, in);
    });
    benchmark::DoNotOptimize(out.data());
  }
  const double pairs = static_cast<double>(count_candidate_pairs(search.grid()));
  state.counters["candidate_pairs/particle"] = pairs / static_cast<double>(n);
  state.counters["pairs/s"] = benchmark::Counter(pairs * state.iterations(), benchmark::Counter::kIsRate);
  bench::add_arch_label(state, std::is_same_v<T, real> ? " scalar" : " SIMD");
}
BENCHMARK(BM_traverse_sorted<real>)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_traverse_sorted<real_batch>)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

/// Same cells and candidates, but particles stay in their original (random) memory order:
/// each candidate is reached through the permutation, as an unsorted cell list would.
static void BM_traverse_shuffled(benchmark::State& state) {
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  ParticleStore store = bench::make_lattice_2d(n, 0);
  CellGrid grid;
  grid.bin(2, store.data(0), store.data(1), n, 2 * 1.3 * 0.1 / 0.8);
  const auto perm = grid.permutation();
  const real *x = store.data(0), *y = store.data(1), *h = store.data(2), *m = store.data(3);
  std::vector<real> out(n);
  for (auto _ : state) {
    parallel_for_particles(grid, [&](ParticleIndex k, std::span<const IndexRange> candidates) {
      const ParticleIndex i = perm[k];
      const real inv_hi = 1 / h[i];
      real sum = 0;
      for (const IndexRange& r : candidates)
        for (ParticleIndex q = r.begin; q < r.end; ++q) {
          const ParticleIndex j = perm[q];
          const real dx = x[i] - x[j], dy = y[i] - y[j];
          sum += m[j] * WendlandC2<2>::value(std::sqrt(dx * dx + dy * dy), inv_hi);
        }
      out[i] = sum;
    });
    benchmark::DoNotOptimize(out.data());
  }
  const double pairs = static_cast<double>(count_candidate_pairs(grid));
  state.counters["pairs/s"] = benchmark::Counter(pairs * state.iterations(), benchmark::Counter::kIsRate);
  bench::add_arch_label(state, " scalar, shuffled memory order");
}
BENCHMARK(BM_traverse_shuffled)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();

// Kernel evaluation throughput: Wendland C2 value + gradient factor, scalar against SIMD.
#include <benchmark/benchmark.h>

#include <random>
#include <sstream>

#include "sphswe/core/aligned_buffer.hpp"
#include "sphswe/sph/wendland_kernel.hpp"

using namespace sphswe;

template <int Dim, bool Simd>
static void BM_wendland(benchmark::State& state) {
  const std::size_t n = 4096;
  AlignedBuffer<real> r(n), inv_h(n), out(n);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<real> u(0, 2);
  for (std::size_t k = 0; k < n; ++k) {
    r[k] = u(rng);
    inv_h[k] = 1;
  }
  for (auto _ : state) {
    if constexpr (Simd) {
      for (std::size_t k = 0; k < n; k += simd_width) {
        const real_batch rb = real_batch::load_aligned(r.data() + k), ib = real_batch::load_aligned(inv_h.data() + k);
        (WendlandC2<Dim>::value(rb, ib) + WendlandC2<Dim>::gradient_factor(rb, ib)).store_aligned(out.data() + k);
      }
    } else {
      for (std::size_t k = 0; k < n; ++k)
        out[k] = WendlandC2<Dim>::value(r[k], inv_h[k]) + WendlandC2<Dim>::gradient_factor(r[k], inv_h[k]);
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["evaluations/s"] = benchmark::Counter(static_cast<double>(n) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["ns/evaluation"] = benchmark::Counter(static_cast<double>(n) * 1e-9,
                                                       benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  std::ostringstream label;
  label << "xsimd " << simd_arch_name() << (Simd ? " SIMD" : " scalar");
  state.SetLabel(label.str());
}
// The compiler may auto-vectorise the scalar loop too; "scalar" means the real-typed template.
BENCHMARK(BM_wendland<1, false>);
BENCHMARK(BM_wendland<1, true>);
BENCHMARK(BM_wendland<2, false>);
BENCHMARK(BM_wendland<2, true>);

BENCHMARK_MAIN();

#pragma once
// Shared scene builders for the benchmarks: a jittered square lattice of particles with
// spacing dx and h = 1.3 dx (about 21 neighbours in 2D within 2h), stored in random order.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "sphswe/core/particle_store.hpp"

namespace sphswe::bench {

/// A 2D store with `extra_fields` more cold fields beyond x, y, h, m (hot).
inline ParticleStore make_lattice_2d(std::size_t n, int extra_fields, std::uint64_t seed = 1) {
  FieldRegistry r;
  r.add({"x", "m", "x", FieldAccess::hot, 1e30});
  r.add({"y", "m", "y", FieldAccess::hot, 1e30});
  r.add({"h", "m", "smoothing length", FieldAccess::hot, 1});
  r.add({"m", "m^3", "volume", FieldAccess::hot, 0});
  for (int k = 0; k < extra_fields; ++k) {
    std::string name = "f";
    name += std::to_string(k);
    r.add({name, "1", "payload", FieldAccess::cold, 0});
  }
  ParticleStore store("particles2d", std::move(r));
  store.append(n);
  const std::size_t side = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
  const real dx = 0.1;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<real> jitter(-0.2 * dx, 0.2 * dx);
  std::vector<std::size_t> slot(n);
  for (std::size_t k = 0; k < n; ++k) slot[k] = k;
  std::shuffle(slot.begin(), slot.end(), rng);  // memory order unrelated to space
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = slot[k];
    store.data(0)[i] = (k % side) * dx + jitter(rng);
    store.data(1)[i] = (k / side) * dx + jitter(rng);
    store.data(2)[i] = 1.3 * dx;
    store.data(3)[i] = dx * dx;
    for (int f = 0; f < extra_fields; ++f) store.data(4 + f)[i] = static_cast<real>(k + f);
  }
  return store;
}

/// Counter giving wall nanoseconds per item (items processed per iteration).
inline benchmark::Counter ns_per_item(std::size_t items_per_iteration) {
  return benchmark::Counter(static_cast<double>(items_per_iteration) * 1e-9,
                            benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

/// Label naming the xsimd architecture that ran, plus a note (built with a stream: GCC 12's
/// -Wrestrict misfires on chained std::string operator+, GCC PR 105329).
inline void add_arch_label(benchmark::State& state, const char* note = "") {
  std::ostringstream label;
  label << "xsimd " << simd_arch_name() << note;
  state.SetLabel(label.str());
}

}  // namespace sphswe::bench

#pragma once
// xsimd aliases used by every vectorised loop. The engine is compiled for one
// architecture (the build machine's with -march=native, see CMakeLists.txt);
// `simd_arch_name()` reports which one ran, for summaries and benchmarks.
#include <cstddef>
#include <xsimd/xsimd.hpp>

namespace sphswe {

using real = double;  ///< all physics runs in double precision
using simd_arch = xsimd::default_arch;
using real_batch = xsimd::batch<real, simd_arch>;
using real_batch_bool = xsimd::batch_bool<real, simd_arch>;
inline constexpr std::size_t simd_width = real_batch::size;

/// Rounds `n` up to a whole number of SIMD batches.
constexpr std::size_t round_up_to_batch(std::size_t n) noexcept {
  return (n + simd_width - 1) / simd_width * simd_width;
}

/// Name of the xsimd architecture this binary was compiled for ("avx512bw", "avx2", ...).
inline const char* simd_arch_name() noexcept { return simd_arch::name(); }

}  // namespace sphswe

namespace sphswe {

// Scalar twins of the xsimd operations the kernels use, so one template serves
// `real` and `real_batch` alike (xsimd 8.1 has no scalar select).
inline real select(bool condition, real if_true, real if_false) noexcept {
  return condition ? if_true : if_false;
}
inline real_batch select(const real_batch_bool& condition, const real_batch& if_true,
                         const real_batch& if_false) noexcept {
  return xsimd::select(condition, if_true, if_false);
}

/// The lanes of a mask as bits, lane k in bit k (a scalar mask: bit 0).
inline unsigned lane_bits(bool mask) noexcept { return mask ? 1u : 0u; }
inline unsigned lane_bits(const real_batch_bool& mask) noexcept {
  static_assert(real_batch::size <= 32);
  alignas(simd_arch::alignment()) bool lanes[real_batch::size];
  mask.store_aligned(lanes);
  unsigned bits = 0;
  for (std::size_t k = 0; k < real_batch::size; ++k) bits |= static_cast<unsigned>(lanes[k]) << k;
  return bits;
}

/// Sum of the lanes of an accumulator (the value itself for a scalar).
inline real horizontal_sum(real v) noexcept { return v; }
inline real horizontal_sum(const real_batch& v) noexcept { return xsimd::hadd(v); }

/// Largest lane of an accumulator (the value itself for a scalar).
inline real horizontal_max(real v) noexcept { return v; }
inline real horizontal_max(const real_batch& v) noexcept {
  alignas(simd_arch::alignment()) real lanes[real_batch::size];
  v.store_aligned(lanes);
  real largest = lanes[0];
  for (std::size_t k = 1; k < real_batch::size; ++k) largest = lanes[k] > largest ? lanes[k] : largest;
  return largest;
}

}  // namespace sphswe

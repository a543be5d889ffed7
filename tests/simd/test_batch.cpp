// simd/batch.hpp: the scalar twins and helpers one kernel template uses for real and real_batch.
#include <doctest/doctest.h>

#include "sphswe/simd/batch.hpp"

using namespace sphswe;

TEST_CASE("lane_bits: lane k of a mask is bit k, for scalars and batches") {
  CHECK(lane_bits(true) == 1u);
  CHECK(lane_bits(false) == 0u);
  alignas(simd_arch::alignment()) real values[real_batch::size];
  for (std::size_t k = 0; k < real_batch::size; ++k) values[k] = static_cast<real>(k);
  const real_batch lanes = real_batch::load_aligned(values);
  unsigned odd = 0, all = 0;
  for (std::size_t k = 0; k < real_batch::size; ++k) {
    all |= 1u << k;
    if (k % 2 == 1) odd |= 1u << k;
  }
  MESSAGE("xsimd " << simd_arch_name() << ", " << real_batch::size << " lanes");
  CHECK(lane_bits(lanes >= real_batch(0)) == all);
  CHECK(lane_bits(lanes < real_batch(0)) == 0u);
  CHECK(lane_bits(xsimd::fmod(lanes, real_batch(2)) == real_batch(1)) == odd);
  CHECK(lane_bits(lanes == real_batch(2)) == (real_batch::size > 2 ? 4u : 0u));
}

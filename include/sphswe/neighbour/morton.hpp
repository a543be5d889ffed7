#pragma once
// Morton (Z-order) codes: interleaved bits of 2D cell coordinates, so cells close in space
// are mostly close in memory at every scale.
#include <cstdint>
#include <type_traits>
#if defined(__BMI2__)
#include <immintrin.h>
#endif

namespace sphswe {

/// Spreads the low 32 bits of v over the even bits of a 64-bit word.
constexpr std::uint64_t morton_spread_bits(std::uint64_t v) noexcept {
  v &= 0xffffffffULL;
  v = (v | (v << 16)) & 0x0000ffff0000ffffULL;
  v = (v | (v << 8)) & 0x00ff00ff00ff00ffULL;
  v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0fULL;
  v = (v | (v << 2)) & 0x3333333333333333ULL;
  v = (v | (v << 1)) & 0x5555555555555555ULL;
  return v;
}

constexpr std::uint64_t morton_encode(std::uint32_t ix, std::uint32_t iy) noexcept {
#if defined(__BMI2__)
  // One bit-deposit instruction per coordinate where the CPU has BMI2.
  if (!std::is_constant_evaluated())
    return _pdep_u64(ix, 0x5555555555555555ULL) | _pdep_u64(iy, 0xaaaaaaaaaaaaaaaaULL);
#endif
  return morton_spread_bits(ix) | (morton_spread_bits(iy) << 1);
}

/// Inverse of morton_spread_bits.
constexpr std::uint32_t morton_compact_bits(std::uint64_t v) noexcept {
  v &= 0x5555555555555555ULL;
  v = (v | (v >> 1)) & 0x3333333333333333ULL;
  v = (v | (v >> 2)) & 0x0f0f0f0f0f0f0f0fULL;
  v = (v | (v >> 4)) & 0x00ff00ff00ff00ffULL;
  v = (v | (v >> 8)) & 0x0000ffff0000ffffULL;
  v = (v | (v >> 16)) & 0x00000000ffffffffULL;
  return static_cast<std::uint32_t>(v);
}

constexpr void morton_decode(std::uint64_t code, std::uint32_t& ix, std::uint32_t& iy) noexcept {
  ix = morton_compact_bits(code);
  iy = morton_compact_bits(code >> 1);
}

}  // namespace sphswe

#include <doctest/doctest.h>

#include <random>

#include "sphswe/neighbour/morton.hpp"

using namespace sphswe;

TEST_CASE("Morton codes interleave bits and decode back") {
  CHECK(morton_encode(0, 0) == 0);
  CHECK(morton_encode(1, 0) == 1);
  CHECK(morton_encode(0, 1) == 2);
  CHECK(morton_encode(3, 3) == 15);
  CHECK(morton_encode(2, 0) == 4);
  std::mt19937 rng(3);
  for (int k = 0; k < 10000; ++k) {
    const std::uint32_t ix = rng(), iy = rng();
    std::uint32_t dx, dy;
    morton_decode(morton_encode(ix, iy), dx, dy);
    CHECK(dx == ix);
    CHECK(dy == iy);
  }
}

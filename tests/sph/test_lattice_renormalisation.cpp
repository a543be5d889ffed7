// The lattice's gradient renormalisation: its continuum limit, and the lattice sum at the
// engine's h against an independent evaluation (the kernel's radial integral does not give it:
// at h = 1.3 dx the lattice sum is a few per cent off the continuum's 1).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>

#include "sphswe/sph/lattice_renormalisation.hpp"

using namespace sphswe;

TEST_CASE("lattice lbar tends to the continuum's 1 as h grows, and is a few per cent off at h = 1.3 dx") {
  for (real h_factor : {1.3, 2.0, 4.0, 8.0}) {
    const real l1 = lattice_lbar<1>(h_factor), l2 = lattice_lbar<2>(h_factor);
    std::printf("h = %.1f dx: lattice lbar 1D %.5f, 2D %.5f\n", h_factor, l1, l2);
    if (h_factor >= 4) {
      CHECK(std::abs(l1 - 1) < 1e-3);
      CHECK(std::abs(l2 - 1) < 1e-3);
    }
  }
  // h = 1.3 dx by hand: 1D, the neighbours at r = 1 and 2 (q = 0.769, 1.538): -2 sum F r^2.
  const real h = 1.3, sigma1 = 0.75;
  real by_hand = 0;
  for (int a : {1, 2}) {
    const real t = 1 - 0.5 * a / h;
    by_hand += 2 * 5 * sigma1 / (h * h * h) * t * t * t * a * a;
  }
  CHECK(lattice_lbar<1>(1.3) == doctest::Approx(by_hand).epsilon(1e-12));
  CHECK(lattice_lbar<1>(1.3) < 0.97);
  CHECK(lattice_lbar<2>(1.3) < 0.98);
}

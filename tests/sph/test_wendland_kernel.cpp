// Wendland C2: normalisation, gradient against finite differences, SIMD against scalar.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "sphswe/sph/wendland_kernel.hpp"

using namespace sphswe;

TEST_CASE("Wendland C2 integrates to one in 1D and 2D") {
  const real h = 0.37, inv_h = 1 / h;
  // 1D: composite Simpson over [-2h, 2h]; the kernel is C2, so 20000 panels are ample.
  const int panels = 20000;
  const real a = -2 * h, step = 4 * h / panels;
  real sum1 = 0;
  for (int k = 0; k <= panels; ++k) {
    const real w = WendlandC2<1>::value(std::abs(a + k * step), inv_h);
    sum1 += w * (k == 0 || k == panels ? 1 : (k % 2 ? 4 : 2));
  }
  sum1 *= step / 3;
  // 2D: radial integral 2 pi r w(r) dr over [0, 2h].
  const real dr = 2 * h / panels;
  real sum2 = 0;
  for (int k = 0; k <= panels; ++k) {
    const real r = k * dr;
    const real f = 2 * std::numbers::pi * r * WendlandC2<2>::value(r, inv_h);
    sum2 += f * (k == 0 || k == panels ? 1 : (k % 2 ? 4 : 2));
  }
  sum2 *= dr / 3;
  std::printf("kernel normalisation error: 1D %.3e, 2D %.3e\n", std::abs(sum1 - 1), std::abs(sum2 - 1));
  CHECK(std::abs(sum1 - 1) < 1e-6);
  CHECK(std::abs(sum2 - 1) < 1e-6);
  CHECK(WendlandC2<2>::value(2 * h, inv_h) == 0);
  CHECK(WendlandC2<2>::value(3 * h, inv_h) == 0);
  CHECK(WendlandC2<1>::gradient_factor(2.5 * h, inv_h) == 0);
}

template <int Dim>
void check_gradient_against_finite_differences() {
  const real h = 0.8, inv_h = 1 / h;
  real worst = 0;
  for (real r = 0.01; r < 2 * h - 0.01; r += 0.013) {
    const real eps = 1e-6;
    const real dwdr = (WendlandC2<Dim>::value(r + eps, inv_h) - WendlandC2<Dim>::value(r - eps, inv_h)) / (2 * eps);
    const real analytic = WendlandC2<Dim>::gradient_factor(r, inv_h) * r;
    const real scale = std::abs(WendlandC2<Dim>::gradient_factor(h, inv_h) * h);
    worst = std::max(worst, std::abs(dwdr - analytic) / scale);
  }
  std::printf("kernel gradient vs central differences (%dD): max relative error %.3e\n", Dim, worst);
  CHECK(worst < 1e-7);
}

TEST_CASE("Wendland C2 gradient matches finite differences") {
  check_gradient_against_finite_differences<1>();
  check_gradient_against_finite_differences<2>();
}

template <int Dim>
void check_simd_against_scalar() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<real> r_dist(0, 2.5), h_dist(0.1, 2);
  real worst = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    alignas(64) real r[simd_width], inv_h[simd_width], w[simd_width], f[simd_width];
    for (std::size_t k = 0; k < simd_width; ++k) {
      inv_h[k] = 1 / h_dist(rng);
      r[k] = r_dist(rng) / inv_h[k];
    }
    const real_batch rb = real_batch::load_aligned(r), ib = real_batch::load_aligned(inv_h);
    WendlandC2<Dim>::value(rb, ib).store_aligned(w);
    WendlandC2<Dim>::gradient_factor(rb, ib).store_aligned(f);
    for (std::size_t k = 0; k < simd_width; ++k) {
      const real ws = WendlandC2<Dim>::value(r[k], inv_h[k]);
      const real fs = WendlandC2<Dim>::gradient_factor(r[k], inv_h[k]);
      worst = std::max({worst, std::abs(w[k] - ws) / (std::abs(ws) + 1e-300) * (ws != 0),
                        std::abs(f[k] - fs) / (std::abs(fs) + 1e-300) * (fs != 0)});
      CHECK((ws == 0) == (w[k] == 0));
    }
  }
  std::printf("kernel SIMD (%s, %zu lanes) vs scalar (%dD): max relative difference %.3e\n", simd_arch_name(),
              simd_width, Dim, worst);
  CHECK(worst < 1e-14);
}

TEST_CASE("Wendland C2 SIMD batches equal scalar evaluation") {
  check_simd_against_scalar<1>();
  check_simd_against_scalar<2>();
}

TEST_CASE("Wendland C2 h-derivative matches finite differences") {
  for (real r : {0.0, 0.1, 0.5, 1.0, 1.7}) {
    const real h = 0.9, eps = 1e-6;
    const real fd1 = (WendlandC2<1>::value(r, 1 / (h + eps)) - WendlandC2<1>::value(r, 1 / (h - eps))) / (2 * eps);
    const real fd2 = (WendlandC2<2>::value(r, 1 / (h + eps)) - WendlandC2<2>::value(r, 1 / (h - eps))) / (2 * eps);
    CHECK(WendlandC2<1>::h_derivative(r, 1 / h) == doctest::Approx(fd1).epsilon(1e-6));
    CHECK(WendlandC2<2>::h_derivative(r, 1 / h) == doctest::Approx(fd2).epsilon(1e-6));
  }
}

#pragma once
// Wendland C2 kernel with support 2h, in 1D and 2D (the seed's choice, MODEL.md section 2):
//   w(r, h) = sigma_D / h^D (1 + 2q)(1 - q/2)^4,  q = r/h < 2,
//   sigma_1 = 3/4, sigma_2 = 7/(4 pi)   (Wendland 1995; Dehnen & Aly 2012 for the 1D use).
// The gradient with respect to the first particle is  grad_i w = r_ij F(r, h) with
//   F = dw/dr / r = -5 sigma_D / h^(D+2) (1 - q/2)^3,
// which needs no division by r, so it is finite at r = 0.
// Written once as templates over T = real or real_batch (xsimd), so scalar tails and SIMD
// bodies share the formula.
#include <numbers>

#include "sphswe/simd/batch.hpp"

namespace sphswe {

template <int Dim>
struct WendlandC2 {
  static_assert(Dim == 1 || Dim == 2, "the engine works in 1D and 2D");
  static constexpr real sigma = Dim == 1 ? real(3) / 4 : real(7) / (4 * std::numbers::pi_v<real>);
  static constexpr real support = 2;  ///< in units of h

  static constexpr real inv_h_pow_dim(real inv_h) noexcept { return Dim == 1 ? inv_h : inv_h * inv_h; }
  template <class T>
  static T inv_h_pow_dim(const T& inv_h) noexcept {
    if constexpr (Dim == 1) return inv_h;
    else return inv_h * inv_h;
  }

  /// Kernel value; zero for q >= 2.
  template <class T>
  static T value(const T& r, const T& inv_h) noexcept {
    const T q = r * inv_h;
    const T t = xsimd::max(T(1) - T(0.5) * q, T(0));
    const T t2 = t * t;
    return T(sigma) * inv_h_pow_dim(inv_h) * (T(1) + T(2) * q) * (t2 * t2);
  }

  /// dw/dh = -sigma h^-(D+1) [D f(q) + q f'(q)], f(q) = (1 + 2q)(1 - q/2)^4,
  /// f'(q) = -5 q (1 - q/2)^3; the grad-h (Omega) factor needs it.
  template <class T>
  static T h_derivative(const T& r, const T& inv_h) noexcept {
    const T q = r * inv_h;
    const T t = xsimd::max(T(1) - T(0.5) * q, T(0));
    const T t3 = t * t * t;
    const T f = (T(1) + T(2) * q) * t3 * t;
    const T df = T(-5) * q * t3;
    return T(-sigma) * inv_h_pow_dim(inv_h) * inv_h * (T(Dim) * f + q * df);
  }

  /// F(r, h) such that grad_i w_ij = r_ij * F; zero for q >= 2.
  template <class T>
  static T gradient_factor(const T& r, const T& inv_h) noexcept {
    const T q = r * inv_h;
    const T t = xsimd::max(T(1) - T(0.5) * q, T(0));
    return T(-5 * sigma) * inv_h_pow_dim(inv_h) * inv_h * inv_h * (t * t * t);
  }
};

}  // namespace sphswe

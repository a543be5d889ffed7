#include "sphswe/boundary/characteristic.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace sphswe::boundary {
namespace {

// 16-point Gauss-Legendre on [0, 1].
constexpr std::array<real, 8> gauss_x{0.0950125098376374, 0.2816035507792589, 0.4580167776572274, 0.6178762444026438,
                                      0.7554044083550030, 0.8656312023878318, 0.9445750230732326, 0.9894009349916499};
constexpr std::array<real, 8> gauss_w{0.1894506104550685, 0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
                                      0.1246289712555339, 0.0951585116824928, 0.0622535239386479, 0.0271524594117541};

/// Root of an increasing f on [lo, hi] with f(lo) < 0 < f(hi), to 1e-13 relative: regula falsi
/// with the Illinois halving of the end that stays (Dowell & Jarratt 1971), which keeps the
/// bracket and needs about 10 evaluations where bisection needs 45; each evaluation of w(d) is
/// a 16-point quadrature, and a 1D open end solves once or three times a step. A secant that is
/// not finite or leaves the bracket (f(0) may be -inf, as Q / A(0) is) bisects instead.
template <class F>
real bracketed_root(F&& f, real lo, real hi) {
  real f_lo = f(lo), f_hi = f(hi);
  int kept = 0;  // which end the last step kept: -1 lo, +1 hi
  for (int k = 0; k < 200 && hi - lo > 1e-13 * hi; ++k) {
    real x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    const real fx = f(x);
    if (fx < 0) {
      lo = x;
      f_lo = fx;
      if (kept == 1) f_hi *= 0.5;  // hi kept twice running: halve its weight (Illinois)
      kept = 1;
    } else if (fx > 0) {
      hi = x;
      f_hi = fx;
      if (kept == -1) f_lo *= 0.5;
      kept = -1;
    } else {
      return x;
    }
  }
  return 0.5 * (lo + hi);
}

/// A depth above which f (increasing) is positive, found by doubling from `start`.
template <class F>
real upper_bracket(F&& f, real start) {
  real hi = std::max(start, real(1e-6));
  for (int k = 0; k < 200 && !(f(hi) > 0); ++k) hi *= 2;
  return hi;
}

}  // namespace

Section Section::wide(real width) {
  return {[width](real d) { return width * d; }, [width](real) { return width; }, [](real d) { return d; }};
}

real riemann_function(const Section& section, real depth, real g) {
  if (!(depth > 0)) return 0;
  // e = d s^2 takes out the 1/sqrt(e) singularity at the bed: the integrand
  // 2 d s sqrt(g B / A(d s^2)) tends to 2 sqrt(g d) as s -> 0 (constant for a rectangle).
  real sum = 0;
  for (std::size_t k = 0; k < gauss_x.size(); ++k)
    for (const real s : {0.5 * (1 - gauss_x[k]), 0.5 * (1 + gauss_x[k])}) {
      const real e = depth * s * s;
      sum += 0.5 * gauss_w[k] * 2 * depth * s * std::sqrt(g * section.top_width(e) / section.area(e));
    }
  return sum;
}

State inflow_with_discharge(const Section& section, real discharge, real r_plus, real g) {
  // No discharge (a hydrograph that starts at 0) is a closed end: u = 0 and w(d) = r_plus, the
  // interior's depth, not a dry buffer.
  const bool closed = !(discharge > 0);
  if (closed && !(r_plus > 0)) return {0, 0};
  const auto inflow_speed = [&](real d) { return closed ? real(0) : discharge / section.area(d); };
  const auto f = [&](real d) { return riemann_function(section, d, g) - inflow_speed(d) - r_plus; };
  const real d = bracketed_root(f, 0, upper_bracket(f, 1.0));
  return {d, -inflow_speed(d)};
}

State with_stage(const Section& section, real depth, real r_plus, real g) {
  const real d = std::max(depth, real(0));
  return {d, d > 0 ? r_plus - riemann_function(section, d, g) : real(0)};
}

State outflow_with_rating(const Section& section, const std::function<real(real)>& rating, real r_plus, real g) {
  if (!(r_plus > 0)) return {0, 0};
  // The flux A (R+ - w) rises to its maximum at critical flow (u_n = c) and falls beyond:
  // find the critical depth of R+ (d/dd [A (R+ - w)] = B (u_n - c) = 0).
  const auto w = [&](real d) { return riemann_function(section, d, g); };
  const real d_zero = bracketed_root([&](real d) { return w(d) - r_plus; }, 0, upper_bracket([&](real d) { return w(d) - r_plus; }, 1.0));
  const auto excess_speed = [&](real d) {  // c - u_n on the branch u_n = R+ - w(d): increasing
    const real c = std::sqrt(g * section.area(d) / section.top_width(d));
    return c - (r_plus - w(d));
  };
  const real d_critical = bracketed_root(excess_speed, 0, d_zero);
  const auto balance = [&](real d) { return section.area(d) * (r_plus - w(d)) - rating(d); };  // falls beyond d_critical
  if (!(balance(d_critical) > 0)) return {d_critical, r_plus - w(d_critical)};
  const real d = bracketed_root([&](real e) { return -balance(e); }, d_critical, d_zero);
  return {d, r_plus - w(d)};
}

State from_invariants(const Section& section, real r_plus, real r_minus, real g) {
  const real target = 0.5 * (r_plus - r_minus);
  if (!(target > 0)) return {0, 0};
  const auto f = [&](real d) { return riemann_function(section, d, g) - target; };
  const real d = bracketed_root(f, 0, upper_bracket(f, 1.0));
  return {d, 0.5 * (r_plus + r_minus)};
}

real segment_inflow_speed(real discharge, const std::function<real(std::size_t)>& r_plus,
                          const std::function<real(std::size_t)>& width, std::size_t samples, real g,
                          const std::function<void(std::size_t, real)>& depth_out) {
  // Per unit width w = 2 sqrt(g d): d_k(U) = ((R+_k + U) / 2)^2 / g for R+_k + U > 0.
  const auto depth_at = [&](std::size_t k, real speed) {
    const real w = std::max(r_plus(k) + speed, real(0));
    return 0.25 * w * w / g;
  };
  const auto delivered = [&](real speed) {
    real q = 0;
    for (std::size_t k = 0; k < samples; ++k) q += speed * depth_at(k, speed) * width(k);
    return q - discharge;  // increasing in speed >= 0
  };
  real speed = 0;
  if (discharge > 0) speed = bracketed_root(delivered, 0, upper_bracket(delivered, 1.0));
  for (std::size_t k = 0; k < samples; ++k) depth_out(k, depth_at(k, speed));
  return speed;
}

}  // namespace sphswe::boundary

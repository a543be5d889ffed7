#pragma once
// The characteristic relations an open boundary uses to find the state it does not impose
// (Vacondio et al. 2012; Chang & Chang 2013; Chang, Chang & Garcia 2021; MODEL.md section 4).
//
// Convention: n is the OUTWARD unit normal of the boundary (pointing out of the water), and
// u_n = u . n the normal velocity, so u_n > 0 leaves the domain and u_n < 0 enters it.
// Along the boundary normal the shallow-water equations without sources have the
// characteristics dx_n/dt = u_n + c and dx_n/dt = u_n - c, c = sqrt(g A / B), carrying
//   R+ = u_n + w(d)   and   R- = u_n - w(d),    w(d) = int_0^d sqrt(g B(e) / A(e)) de,
// (du_n +- (c / A) dA = 0 along them, and dA = B dd). For a rectangle (or per unit width in
// 2D) w = 2 sqrt(g d), the familiar u +- 2c.
// Sign checks: at a boundary with subcritical flow (|u_n| < c), u_n + c > 0, so C+ runs from
// the interior OUT to the boundary: R+ is known from the interior, and one condition comes
// from outside. u_n - c < 0: C- comes IN from outside and carries the imposed datum. So:
//   * subcritical inflow (u_n < 0) and subcritical outflow (u_n > 0): one datum (Q, or the
//     stage, or a rating Q(level)); the other from R+_b = R+_interior;
//   * supercritical inflow (u_n < -c): both characteristics enter: depth and Q both given;
//   * supercritical outflow (u_n > c): both leave: nothing is imposed (extrapolate).
// Check by example: still water of depth d_i inside, a stage d_b > d_i imposed outside:
// u_n,b = R+ - w(d_b) = w(d_i) - w(d_b) < 0, water flows in, as it must.
#include <functional>

#include "sphswe/simd/batch.hpp"

namespace sphswe::boundary {

/// The cross-section the boundary sees, as functions of depth d above its bed: area A(d),
/// top width B(d), hydraulic radius R(d). 2D boundaries use it per unit width (A = d, B = 1).
struct Section {
  std::function<real(real)> area, top_width, hydraulic_radius;
  /// A wide rectangle: A = width d, B = width, R = d (friction on the bed only; 2D edges).
  static Section wide(real width);
  /// Per unit width: wide(1).
  static Section unit_width() { return wide(1); }
};

/// Depth and outward normal velocity at a boundary.
struct State {
  real depth = 0;
  real normal_velocity = 0;  ///< u . n, n outward: > 0 leaves the domain
};

/// w(d) = int_0^d sqrt(g B / A) de (exact 2 sqrt(g d) for a rectangle; quadrature otherwise).
real riemann_function(const Section& section, real depth, real g);
/// The outgoing invariant R+ = u_n + w(d) of an interior state.
inline real outgoing_invariant(const Section& section, const State& interior, real g) {
  return interior.normal_velocity + riemann_function(section, interior.depth, g);
}

/// Subcritical inflow of discharge Q >= 0 (m^3/s; per unit width in 2D): the depth with
/// w(d) - Q / A(d) = R+, unique because the left side increases with d. u_n = -Q / A.
State inflow_with_discharge(const Section& section, real discharge, real r_plus, real g);
/// Stage (depth above the bed) d_b imposed: u_n = R+ - w(d_b).
State with_stage(const Section& section, real depth, real r_plus, real g);
/// Outflow Q = f(d) (a rating curve, or Manning's normal depth): A(d) (R+ - w(d)) = f(d) on
/// the subcritical branch (d above the critical depth of R+, where the left side falls and
/// the rating rises, so the root is unique); if even critical flow cannot deliver the rating,
/// the boundary chokes at critical depth. `rating` must be non-decreasing in d.
State outflow_with_rating(const Section& section, const std::function<real(real)>& rating, real r_plus, real g);
/// Both invariants given (R+ from the interior, R- from outside): w(d) = (R+ - R-) / 2,
/// u_n = (R+ + R-) / 2. With R- held at the undisturbed state's value an outgoing wave leaves
/// without reflection (an absorbing, "Riemann" boundary).
State from_invariants(const Section& section, real r_plus, real r_minus, real g);
/// 2D subcritical inflow of Q over a segment sampled at points k with lengths width_k and
/// invariants R+_k: one inflow speed U (u_n = -U) for the whole segment, so the discharge is
/// spread by depth (q_k = U d_k), with d_k from w(d_k) = R+_k + U; returns U and fills depths.
real segment_inflow_speed(real discharge, const std::function<real(std::size_t)>& r_plus,
                          const std::function<real(std::size_t)>& width, std::size_t samples, real g,
                          const std::function<void(std::size_t, real)>& depth_out);

}  // namespace sphswe::boundary

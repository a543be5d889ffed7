#pragma once
// How far an interface buffer's state is moved from the other model's towards the state the
// two Riemann invariants meet in at the line (Hedstrom's non-reflecting condition in the form of
// Toro, Shock-Capturing Methods for Free-Surface Shallow Flows, 2001, ch. 5): the outgoing
// invariant R+ = u_n + w(d) from this side's own water next to the line, the incoming one
// R- = u_n - w(d) from the other model's state there (boundary/characteristic.hpp's convention:
// n outward from this side). A bore reaching the line then meets the state it would meet in one
// model, not the other side's state of a step before (water still at rest), which it would
// partly reflect from. In steady flow the two sides agree and the correction vanishes.
// This is boundary::from_invariants for a wide rectangle (w = 2 sqrt(g d), how a 2D edge sees
// itself), in closed form: the general one bisects on a quadrature of w, every step and side.
#include <cmath>

#include "sphswe/boundary/characteristic.hpp"

namespace sphswe::couple {

struct HandOverCorrection {
  real level = 0;             ///< added to the other model's level (m)
  real outward_velocity = 0;  ///< added to its velocity out of this side (m/s)
};

/// own: this side's water next to the line; other: the other model's state at the line (depth
/// above the bed there, velocity out of this side). No correction where either side is dry or
/// not subcritical.
inline HandOverCorrection characteristic_correction(const boundary::State& own, const boundary::State& other,
                                                    real g) noexcept {
  if (!(own.depth > 0 && other.depth > 0)) return {};
  const real c_own = std::sqrt(g * own.depth), c_other = std::sqrt(g * other.depth);
  if (!(std::abs(own.normal_velocity) < c_own && std::abs(other.normal_velocity) < c_other)) return {};
  const real outgoing = own.normal_velocity + 2 * c_own, incoming = other.normal_velocity - 2 * c_other;
  const real c = 0.25 * (outgoing - incoming), u = 0.5 * (outgoing + incoming);
  return {c * c / g - other.depth, u - other.normal_velocity};
}

}  // namespace sphswe::couple

#pragma once
// How far an interface buffer's state is moved from the other model's towards the state the
// two Riemann invariants meet in at the line (subcritical, wide rectangular section; Hedstrom's
// non-reflecting condition in the form of Toro, Shock-Capturing Methods for Free-Surface Shallow
// Flows, 2001, ch. 5): the outgoing invariant u + 2c from this side's own water next to the
// line, the incoming one u - 2c from the other model's state there. A bore reaching the line
// then meets the state it would meet in one model, not the other side's state of a step before
// (water still at rest), which it would partly reflect from.
// In steady flow the two sides agree and the correction vanishes.
#include <cmath>

#include "sphswe/simd/batch.hpp"

namespace sphswe::couple {

struct HandOverCorrection {
  real level = 0;             ///< added to the other model's level (m)
  real outward_velocity = 0;  ///< added to its velocity out of this side (m/s)
};

/// own_*: this side's water next to the line; other_*: the other model's state at the line;
/// velocities out of this side. No correction where either side is dry or not subcritical.
inline HandOverCorrection characteristic_correction(real own_depth, real own_outward_velocity, real other_depth,
                                                    real other_outward_velocity, real g) noexcept {
  if (!(own_depth > 0 && other_depth > 0)) return {};
  const real c_own = std::sqrt(g * own_depth), c_other = std::sqrt(g * other_depth);
  if (!(std::abs(own_outward_velocity) < c_own && std::abs(other_outward_velocity) < c_other)) return {};
  const real outgoing = own_outward_velocity + 2 * c_own, incoming = other_outward_velocity - 2 * c_other;
  const real c = 0.25 * (outgoing - incoming), u = 0.5 * (outgoing + incoming);
  return {c * c / g - other_depth, u - other_outward_velocity};
}

}  // namespace sphswe::couple

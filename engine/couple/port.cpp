#include "sphswe/couple/port.hpp"

#include <algorithm>

namespace sphswe::couple {

PortState Port::at(real distance) const noexcept {
  if (stations.empty()) return {};
  PortState p;
  if (distance <= beyond.front()) p = stations.front();
  else if (distance >= beyond.back()) p = stations.back();
  else {
    const auto k = static_cast<std::size_t>(std::upper_bound(beyond.begin(), beyond.end(), distance) - beyond.begin());
    const real t = (distance - beyond[k - 1]) / (beyond[k] - beyond[k - 1]);
    const PortState &a = stations[k - 1], &b = stations[k];
    p = {a.area + t * (b.area - a.area), a.level + t * (b.level - a.level),
         a.outward_velocity + t * (b.outward_velocity - a.outward_velocity)};
  }
  p.level += level_offset();
  return p;
}

real Port::take(real flux_volume, real elapsed, real relaxation_time) noexcept {
  const real account = received - fed;
  const real flux = std::max(flux_volume, real(0));
  // The correction works on the account as it would stand had the giver handed its water over
  // as it flows rather than a particle at a time: the sawtooth of whole lumps (a 1D particle
  // every 0.94 s in cases/coupled_uniform) swung the take by +-1.2 %, and the region's entry
  // by +-0.4 % in discharge.
  const real smoothed = account + other_in_transit;
  const real correction = relaxation_time > 0 ? smoothed * std::min(elapsed / relaxation_time, real(1)) : smoothed;
  // The account may go negative by one of the giver's lumps: the receiver lends what the giver
  // is about to hand over, rather than hold back a wave front. Before the giver's first lump, by
  // the larger of this step's flux and the giver's water already past the line (its in-transit
  // share): with this step's flux alone, a gentle wave reaching a line with water at rest beyond
  // it found the receiver shut until the giver's first particle had crossed, which the flow held
  // back by that shut receiver had not done after 37 s, and 70 % of a 2.5 cm wave was sent back
  // at every spacing tried; with the flux plus the share the receiver let a bore's front in too
  // early (cases/coupled_seiche/README.md, cases/coupled_dambreak/README.md "The first lump").
  const real loan = reserve > 0 ? std::max(reserve, flux) : std::max(flux, other_in_transit);
  const real taken = std::clamp(flux + correction, real(0), std::max(account + loan, real(0)));
  fed += taken;
  return taken;
}

void Port::set_hand_over(real time, const boundary::State& own, real bed, real g) {
  outgoing.record(time, own);
  const PortState p = at(0);
  hand_over = p.area > 0 ? characteristic_correction(own, {p.level - bed, p.outward_velocity}, g) : HandOverCorrection{};
}

HandOverCorrection Port::hand_over_at(real distance, const PortState& there, real bed, real g) const noexcept {
  return there.area > 0
             ? characteristic_correction(outgoing.reached(distance, g), {there.level - bed, there.outward_velocity}, g)
             : HandOverCorrection{};
}

}  // namespace sphswe::couple

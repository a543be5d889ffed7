#include "sphswe/boundary/buffer_lane.hpp"

#include <algorithm>
#include <cmath>

namespace sphswe::boundary {

void Conveyor::fix_particle_volume(real area, real spacing) {
  // Fixed by the first wet state: a dry start must not latch a vanishing volume.
  if (!(volume_ > 0) && area > 0) volume_ = area * spacing;
}

Conveyor::Plan Conveyor::advance(std::span<const real> beyond, real area, real inward_speed, real elapsed, real depth,
                                 real spacing) {
  fix_particle_volume(area, spacing);
  // The buffer moved with the last step's flux: advance the phase by that volume.
  if (volume_ > 0) phase_ += flux_ * elapsed / volume_;
  Plan plan;
  while (plan.entered < beyond.size() && (phase_ >= 1 || beyond[plan.entered] < 0)) {
    ++plan.entered;
    phase_ = std::max(phase_ - 1, real(0));
  }
  phase_ = std::min(phase_, real(1));
  const bool flowing = area > 0 && inward_speed > 0;
  flux_ = flowing ? area * inward_speed : 0;
  if (!flowing) return plan;
  const real lane_spacing = volume_ / area;
  const auto wanted = static_cast<std::size_t>(std::ceil(depth / lane_spacing)) + 1;
  plan.kept = std::min(wanted, beyond.size() - plan.entered);
  for (std::size_t k = 0; k < wanted; ++k) plan.positions.push_back((static_cast<real>(k) + 1 - phase_) * lane_spacing);
  return plan;
}

Conveyor::Plan Conveyor::advance_fed(std::span<const real> beyond, real area, real volume, real depth,
                                     real spacing) {
  fix_particle_volume(area, spacing);
  receiving_ = true;
  // Fed before the buffer was ever wet: held until there is a particle volume to count it in.
  fed_unplaced_ += volume;
  if (!(volume_ > 0)) return {};
  fed_phase_ += fed_unplaced_ / volume_;
  fed_unplaced_ = 0;
  Plan plan;
  // Only whole fed particle volumes enter; a lane particle that drifted over the line without
  // one is laid back (the buffer's kinematics are not the ledger).
  while (plan.entered < beyond.size() && fed_phase_ >= 1) {
    ++plan.entered;
    fed_phase_ -= 1;
  }
  if (!(area > 0)) return plan;  // a dry buffer: the lane empties, the pending volume waits
  const real lane_spacing = volume_ / area;
  const auto wanted = static_cast<std::size_t>(std::ceil(depth / lane_spacing)) + 1;
  plan.kept = std::min(wanted, beyond.size() - plan.entered);
  // A short lane (more pending than particles) lays its first particle on the line.
  const real phase = std::min(fed_phase_, real(1));
  for (std::size_t k = 0; k < wanted; ++k) plan.positions.push_back((static_cast<real>(k) + 1 - phase) * lane_spacing);
  return plan;
}

real Conveyor::start_receiving(real inside, real area, real spacing) {
  fix_particle_volume(area, spacing);
  if (receiving_ || !(volume_ > 0) || !(area > 0)) return 0;
  // The first particle at (1 - phase) lane spacings beyond the line, one behind the water's.
  const real lane_spacing = volume_ / area;
  const real phase = std::isfinite(inside) ? std::clamp(inside / lane_spacing, real(0), real(0.999)) : fed_phase_;
  const real fed = (phase - fed_phase_) * volume_;
  fed_phase_ = phase;
  return fed;
}

Conveyor::Plan relay_giving_lane(std::span<const real> beyond, std::span<const real> volume, real area, real depth,
                                 real spacing) {
  Conveyor::Plan plan;
  while (plan.dropped < beyond.size() && beyond[plan.dropped] < 0) ++plan.dropped;
  if (!(area > 0)) return plan;
  real at = plan.dropped < beyond.size() ? beyond[plan.dropped] : -1;
  for (std::size_t k = plan.dropped; k < beyond.size(); ++k) {
    if (k > plan.dropped) at += 0.5 * (volume[k - 1] + volume[k]) / area;
    if (at > depth) break;
    plan.positions.push_back(at);
    ++plan.kept;
  }
  for (real b : buffer_fill(plan.kept ? plan.positions.back() : -1, spacing, depth)) plan.positions.push_back(b);
  return plan;
}

Conveyor::Plan keep_lane(std::span<const real> beyond, real depth, real spacing, Refill refill) {
  Conveyor::Plan plan;
  std::size_t inside = 0;
  while (inside < beyond.size() && beyond[inside] < 0) ++inside;
  plan.entered = inside;
  while (inside + plan.kept < beyond.size() && beyond[inside + plan.kept] <= depth) {
    plan.positions.push_back(beyond[inside + plan.kept]);
    ++plan.kept;
  }
  if (refill == Refill::always || plan.kept == 0)
    for (real b : buffer_fill(plan.kept ? plan.positions.back() : -1, spacing, depth)) plan.positions.push_back(b);
  return plan;
}

std::vector<real> buffer_fill(real outermost, real spacing, real depth) {
  std::vector<real> beyond;
  for (real b = outermost < 0 ? 0.5 * spacing : outermost + spacing; b <= depth; b += spacing) beyond.push_back(b);
  return beyond;
}

}  // namespace sphswe::boundary

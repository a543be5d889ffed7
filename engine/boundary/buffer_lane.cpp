#include "sphswe/boundary/buffer_lane.hpp"

#include <algorithm>
#include <cmath>

namespace sphswe::boundary {

Conveyor::Plan Conveyor::advance(std::span<const real> beyond, real area, real inward_speed, real elapsed, real depth,
                                 real spacing) {
  if (!(volume_ > 0)) volume_ = std::max(area, real(1e-12)) * spacing;
  // The buffer moved with the last step's flux: advance the phase by that volume.
  phase_ += flux_ * elapsed / volume_;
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

std::vector<real> buffer_fill(real outermost, real spacing, real depth) {
  std::vector<real> beyond;
  for (real b = outermost < 0 ? 0.5 * spacing : outermost + spacing; b <= depth; b += spacing) beyond.push_back(b);
  return beyond;
}

}  // namespace sphswe::boundary

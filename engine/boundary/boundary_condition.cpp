#include "sphswe/boundary/boundary_condition.hpp"

#include <algorithm>
#include <cmath>

#include "sphswe/core/error.hpp"

namespace sphswe::boundary {

Table::Table(std::vector<std::array<real, 2>> points) : points_(std::move(points)) {
  for (std::size_t k = 1; k < points_.size(); ++k)
    if (!(points_[k][0] > points_[k - 1][0]))
      throw InputError("table points must have strictly increasing first values (point " + std::to_string(k) + ")");
}

real Table::operator()(real x) const noexcept {
  if (points_.empty()) return 0;
  if (!(x > points_.front()[0])) return points_.front()[1];
  if (x >= points_.back()[0]) return points_.back()[1];
  const auto it = std::upper_bound(points_.begin(), points_.end(), x,
                                   [](real v, const std::array<real, 2>& p) { return v < p[0]; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  return a[1] + (x - a[0]) / (b[0] - a[0]) * (b[1] - a[1]);
}

namespace {

/// R- moved towards `target` by dt / relaxation of the way (at once the first time).
void relax(real& incoming, real target, real relaxation, real dt) {
  if (!std::isfinite(incoming)) incoming = target;
  incoming += (target - incoming) * std::min(dt / relaxation, real(1));
}

}  // namespace

State BoundaryCondition::state(real time, real dt, const Section& section, real bed, const State& interior, real g,
                               Memory& memory) const {
  const real w = riemann_function(section, interior.depth, g);
  const real r_plus = interior.normal_velocity + w;
  const real c = interior.depth > 0 ? std::sqrt(g * section.area(interior.depth) / section.top_width(interior.depth)) : 0;
  // Supercritical outflow (u_n > c): both characteristics leave, so no stage or rating can be
  // imposed; the interior state goes out unchanged (the outlet of a transcritical flow).
  const bool outflow_kind = kind == Kind::stage || kind == Kind::rating || kind == Kind::normal_depth;
  if (outflow_kind && interior.depth > 0 && interior.normal_velocity > c) return interior;
  switch (kind) {
    case Kind::discharge: return inflow_with_discharge(section, discharge(time), r_plus, g);
    case Kind::stage: {
      const real d = depth.empty() ? level(time) - bed : depth(time);
      return with_stage(section, d, r_plus, g);
    }
    case Kind::rating: return outflow_with_rating(section, [&](real d) { return rating(bed + d); }, r_plus, g);
    case Kind::normal_depth: {
      const auto manning_rating = [&](real d) {
        return section.area(d) * std::pow(section.hydraulic_radius(d), 2.0 / 3.0) * std::sqrt(friction_slope) / manning;
      };
      if (!(interior.depth > 0) || interior.normal_velocity >= c) return interior;  // dry, or critical
      const State rated = outflow_with_rating(section, manning_rating, r_plus, g);
      // The time over which friction takes over from inertia: u / (g S) (friction relaxes a
      // velocity disturbance at fixed depth at the rate 2 g S / u; the longer u / (g S) reflected
      // least in cases/channel_2d: see that case's README for u / (2 g S) and 2 u / (g S)).
      const real relaxation = std::max(rated.normal_velocity, real(1e-3)) / (g * friction_slope);
      relax(memory.incoming, rated.normal_velocity - riemann_function(section, rated.depth, g), relaxation, dt);
      return from_invariants(section, r_plus, memory.incoming, g);
    }
    case Kind::supercritical_inflow: {
      const real d = depth(time);
      return {d, d > 0 ? -discharge(time) / section.area(d) : real(0)};
    }
    case Kind::free: {
      if (!(relaxation_time > 0) || !(interior.depth > 0)) return interior;
      // Absorbing: R- held at the interior's running mean; inflowing or supercritical water
      // passes through (the mean still follows it).
      relax(memory.incoming, interior.normal_velocity - w, relaxation_time, dt);
      if (!(interior.depth > 0) || interior.normal_velocity >= c || interior.normal_velocity <= 0) return interior;
      return from_invariants(section, r_plus, memory.incoming, g);
    }
    case Kind::interface: return interior;  // the coupler sets an interface's state (couple/port.hpp)
  }
  return interior;
}

}  // namespace sphswe::boundary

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

State BoundaryCondition::state(real time, const Section& section, real bed, const State& interior, real g) const {
  const real r_plus = outgoing_invariant(section, interior, g);
  // Supercritical outflow (u_n > c): both characteristics leave, so no stage or rating can be
  // imposed; the interior state goes out unchanged (the outlet of a transcritical flow).
  const bool outflow_kind = kind == Kind::stage || kind == Kind::rating || kind == Kind::normal_depth;
  if (outflow_kind && interior.depth > 0 &&
      interior.normal_velocity > std::sqrt(g * section.area(interior.depth) / section.top_width(interior.depth)))
    return interior;
  switch (kind) {
    case Kind::discharge: return inflow_with_discharge(section, discharge(time), r_plus, g);
    case Kind::stage: {
      const real d = depth.empty() ? level(time) - bed : depth(time);
      return with_stage(section, d, r_plus, g);
    }
    case Kind::rating:
      return outflow_with_rating(section, [&](real d) { return rating_scale * rating(bed + d); }, r_plus, g);
    case Kind::normal_depth: return outflow_with_rating(section, normal_rating(section), r_plus, g);
    case Kind::supercritical_inflow: {
      const real d = depth(time);
      return {d, d > 0 ? -discharge(time) / section.area(d) : real(0)};
    }
    case Kind::free: return interior;
  }
  return interior;
}

std::function<real(real)> BoundaryCondition::normal_rating(const Section& section) const {
  return [this, &section](real d) {
    return section.area(d) * std::pow(section.hydraulic_radius(d), 2.0 / 3.0) * std::sqrt(friction_slope) / manning;
  };
}

State BoundaryCondition::normal_depth_state(const Section& section, const State& interior, real dt, real& r_minus_mean,
                                            real g) const {
  const real w = riemann_function(section, interior.depth, g);
  const real c = interior.depth > 0 ? std::sqrt(g * section.area(interior.depth) / section.top_width(interior.depth)) : 0;
  if (!(interior.depth > 0) || interior.normal_velocity >= c) return interior;  // supercritical or dry: pass through
  const real r_plus = interior.normal_velocity + w;
  const State rating = outflow_with_rating(section, normal_rating(section), r_plus, g);
  const real target = rating.normal_velocity - riemann_function(section, rating.depth, g);
  if (!std::isfinite(r_minus_mean)) r_minus_mean = target;
  // The time over which friction takes over from inertia: u / (g S) (friction relaxes a velocity
  // disturbance at fixed depth at the rate 2 g S / u; the longer u / (g S) reflected least in
  // cases/channel_2d: 1.8-3.1 % of the pulse against 5.6-7.6 % with u / (2 g S), 4.8-6.6 % with
  // 2 u / (g S), and 21-40 % for the plain rating; see that case's README).
  const real relaxation = std::max(rating.normal_velocity, real(1e-3)) / (g * friction_slope);
  r_minus_mean += (target - r_minus_mean) * std::min(dt / relaxation, real(1));
  return from_invariants(section, r_plus, r_minus_mean, g);
}

State BoundaryCondition::absorbing_state(const Section& section, const State& interior, real dt, real& r_minus_mean,
                                        real g) const {
  const real w = riemann_function(section, interior.depth, g);
  const real r_minus = interior.normal_velocity - w;
  if (!std::isfinite(r_minus_mean)) r_minus_mean = r_minus;
  r_minus_mean += (r_minus - r_minus_mean) * std::min(dt / relaxation_time, real(1));
  const real c = interior.depth > 0 ? std::sqrt(g * section.area(interior.depth) / section.top_width(interior.depth)) : 0;
  if (!(interior.depth > 0) || interior.normal_velocity >= c || interior.normal_velocity <= 0) return interior;
  return from_invariants(section, interior.normal_velocity + w, r_minus_mean, g);
}

}  // namespace sphswe::boundary

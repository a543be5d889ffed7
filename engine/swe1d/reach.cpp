#include "sphswe/swe1d/reach.hpp"

#include <algorithm>
#include <cmath>

#include "sphswe/core/error.hpp"

namespace sphswe::swe1d {

real BedFeature::elevation(real s) const noexcept {
  const real x = s - centre;
  switch (kind) {
    case Kind::gaussian:
      return height * std::exp(-0.5 * x * x / (width * width));
    case Kind::step:
      return x >= 0 ? height : 0;
    case Kind::parabolic_bump:  // Goutal & Maurel 1997: zb = 0.2 - 0.05 (x - 10)^2 on 8 < x < 12
      return std::abs(x) < width ? height * (1 - x * x / (width * width)) : 0;
    case Kind::bowl:  // Thacker 1981 (SWASHES 1D): zb = h0 ((x - L/2)^2 / a^2 - 1)
      return height * (x * x / (width * width) - 1);
  }
  return 0;
}

Reach::Reach(std::string name, std::vector<std::array<real, 2>> centreline, StationSeries sections,
             std::vector<BedFeature> features)
    : name_(std::move(name)), points_(std::move(centreline)), sections_(std::move(sections)),
      features_(std::move(features)) {
  if (points_.size() < 2) throw InputError("reach '" + name_ + "': the centreline needs at least 2 points");
  chainage_.push_back(0);
  for (std::size_t k = 1; k < points_.size(); ++k) {
    const real dx = points_[k][0] - points_[k - 1][0], dy = points_[k][1] - points_[k - 1][1];
    const real len = std::hypot(dx, dy);
    if (!(len > 0))
      throw InputError("reach '" + name_ + "': centreline points " + std::to_string(k - 1) + " and " +
                       std::to_string(k) + " coincide");
    chainage_.push_back(chainage_.back() + len);
  }
}

std::size_t Reach::segment(real s) const noexcept {
  auto it = std::upper_bound(chainage_.begin(), chainage_.end(), s);
  std::size_t k = it == chainage_.begin() ? 0 : static_cast<std::size_t>(it - chainage_.begin()) - 1;
  return std::min(k, points_.size() - 2);
}

std::array<real, 2> Reach::position(real s) const noexcept {
  const std::size_t k = segment(s);
  const real t = std::clamp((s - chainage_[k]) / (chainage_[k + 1] - chainage_[k]), real(0), real(1));
  return {points_[k][0] + t * (points_[k + 1][0] - points_[k][0]), points_[k][1] + t * (points_[k + 1][1] - points_[k][1])};
}

std::array<real, 2> Reach::tangent(real s) const noexcept {
  const std::size_t k = segment(s);
  const real len = chainage_[k + 1] - chainage_[k];
  return {(points_[k + 1][0] - points_[k][0]) / len, (points_[k + 1][1] - points_[k][1]) / len};
}

real Reach::bed(const SectionBlend& blend, real s) const noexcept {
  real z = sections_.invert(blend);
  for (const BedFeature& f : features_) z += f.elevation(s);
  return z;
}

}  // namespace sphswe::swe1d

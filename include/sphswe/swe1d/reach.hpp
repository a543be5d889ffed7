#pragma once
// A reach: the centreline polyline that carries 1D particles, its chainage s (arc length
// from the first point), the cross-sections at stations along s, and the bed elevation.
//
// Bed elevation zb(s) = invert interpolated between stations + analytic bed features
// (Gaussian bump, step, parabolic bump, bowl), so test beds are exact rather than sampled.
// The cross-section's depth is measured from the local bed: d = level - zb(s).
#include <array>
#include <string>
#include <vector>

#include "sphswe/swe1d/cross_section.hpp"

namespace sphswe::swe1d {

struct BedFeature {
  enum class Kind { gaussian, step, parabolic_bump, bowl };
  Kind kind = Kind::gaussian;
  real centre = 0;  ///< s of the feature's centre, or of the step (m)
  real height = 0;  ///< gaussian/parabolic bump/step height; bowl: depth h0 below the rim (m)
  real width = 1;   ///< gaussian: standard deviation; parabolic bump: half width; bowl: a (m)
  real elevation(real s) const noexcept;
};

class Reach {
 public:
  Reach(std::string name, std::vector<std::array<real, 2>> centreline, StationSeries sections,
        std::vector<BedFeature> features);

  const std::string& name() const noexcept { return name_; }
  real length() const noexcept { return chainage_.back(); }
  /// Centreline point at chainage s (clamped to the ends).
  std::array<real, 2> position(real s) const noexcept;
  /// Unit tangent of the centreline at s (direction of increasing s).
  std::array<real, 2> tangent(real s) const noexcept;
  const StationSeries& sections() const noexcept { return sections_; }
  /// Bed elevation (m): the invert of the section at s plus the bed features.
  real bed(const SectionBlend& blend, real s) const noexcept;
  real bed(real s) const noexcept { return bed(sections_.blend_at(s), s); }
  /// dzb/ds at an end, over the last `ds` of the reach (open ends: the bed beyond, normal depth).
  real end_slope(bool upstream, real ds) const noexcept {
    return upstream ? (bed(ds) - bed(0)) / ds : (bed(length()) - bed(length() - ds)) / ds;
  }

 private:
  std::size_t segment(real s) const noexcept;
  std::string name_;
  std::vector<std::array<real, 2>> points_;
  std::vector<real> chainage_;
  StationSeries sections_;
  std::vector<BedFeature> features_;
};

}  // namespace sphswe::swe1d

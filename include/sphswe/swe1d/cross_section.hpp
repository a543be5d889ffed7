#pragma once
// Cross-section geometry for the 1D (area-averaged) shallow-water solver.
//
// A particle at chainage s has depth d >= 0 measured from the section's lowest bed point (the
// invert). From d the section gives the wetted area A, top width B = dA/dd, wetted perimeter P,
// hydraulic radius R = A/P and the hydrostatic thrust I1 = int_0^d (d - eta) b(eta) deta
// (force rho g I1: the I1 of the conservative Saint-Venant equations, Cunge, Holly & Verwey
// 1980, "Practical aspects of computational river hydraulics", ch. 2; geometric elements as
// in Chow 1959, "Open-channel hydraulics", table 2-1).
//
// Three layers:
//   CrossSection   one station, exact (rectangular, trapezoidal, surveyed (y, z) polyline);
//   SectionTable   the same station tabulated on uniform depth nodes, O(1) queries for the
//                  hot loop;
//   StationSeries  stations along s, geometry at equal depth blended linearly in s.
//
// Surveyed sections. The water level is flat across the whole section (as usual in 1D models):
// every part of [y_0, y_last] whose bed is below the level is wet, even if it is a separate
// sub-channel. Above the survey the section is closed by vertical walls standing on the two
// end points, so the lower bank is extended vertically from its top while the other bank
// continues as surveyed up to its own top, then vertically too. Hence B is the width of
// {y in [y_0, y_last] : z(y) < level}, never decreases, and is constant once the level passes
// the highest point; the walls count in P (as the walls of a rectangular channel do) but add
// nothing to A or B. A(d) is continuous and strictly increasing for d > 0.
//
// Conventions: negative depths/areas are treated as 0; NaN propagates. Top width and perimeter
// are right limits where they jump (a flat surveyed segment counts as wet when the water just
// reaches it), so a rectangle given as points has B(0) = bottom width, like the factory.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "sphswe/simd/batch.hpp"

namespace sphswe::swe1d {

class CrossSection {
 public:
  enum class Kind { rectangular, trapezoidal, surveyed };

  /// Rectangle of the given bottom width (m, > 0). Smooth walls take no friction: the wetted
  /// perimeter is the bottom width alone (R = A / b = d), as a 2D region's free-slip walls
  /// have it, so a reach can continue a 2D channel with the same friction (couple/coupler.hpp).
  static CrossSection rectangular(real bottom_width, bool smooth_walls = false);
  /// Trapezoid: bottom width (m, >= 0) and side slopes (horizontal per vertical, >= 0); a
  /// triangle has bottom width 0, but bottom width and both slopes cannot all be 0.
  static CrossSection trapezoidal(real bottom_width, real side_slope_left, real side_slope_right);
  /// Surveyed polyline of (y, z): y across the channel, strictly increasing; z elevation (m).
  /// At least 3 points. Depths are measured from min z (kept as invert_elevation(); a
  /// StationSeries takes the station's invert elevation separately). An end point may be the
  /// lowest (bank_top_depth() is then 0). Building costs O(points x distinct heights).
  static CrossSection surveyed(std::vector<std::array<real, 2>> yz);

  Kind kind() const noexcept { return kind_; }
  real area(real d) const noexcept;
  real top_width(real d) const noexcept;
  real wetted_perimeter(real d) const noexcept;
  /// A/P; 0 at d = 0.
  real hydraulic_radius(real d) const noexcept;
  /// I1 (m^3), with dI1/dd = A.
  real thrust(real d) const noexcept;
  /// Inverse of area(); exact up to rounding.
  real depth_of_area(real A) const noexcept;
  /// Depth at which the lower bank top of a surveyed section is reached (vertical walls
  /// above); infinity for rectangular and trapezoidal sections.
  real bank_top_depth() const noexcept { return bank_top_depth_; }
  /// Surveyed sections: the elevation of the invert in the survey's datum (min z); else 0.
  real invert_elevation() const noexcept { return invert_elevation_; }
  /// dP/dd of the vertical walls above the section: 2, or 0 for smooth walls.
  real wall_perimeter_rate() const noexcept { return wall_perimeter_rate_; }

  /// The exact geometry is piecewise polynomial in d: between consecutive breakpoints (the
  /// distinct bed heights of a survey) B and P are linear. One piece, valid from depth `d` up
  /// to the next piece's depth; B and P are right limits at `d`.
  struct Piece {
    real d, A, B, dB, I1, P, dP;  ///< dB = dB/dd, dP = dP/dd on the piece
  };
  const std::vector<Piece>& pieces() const noexcept { return pieces_; }
  /// Integrals of B over [lo, hi] (= A(hi) - A(lo)) and of (hi - eta) B(eta), summed piece by
  /// piece from non-negative terms (no cancellation); used to fit tables.
  std::array<real, 2> width_moments(real lo, real hi) const noexcept;

 private:
  CrossSection() = default;
  std::size_t piece_at_depth(real d) const noexcept;

  Kind kind_ = Kind::rectangular;
  std::vector<Piece> pieces_;  ///< pieces_[0].d = 0, increasing d
  real bank_top_depth_ = std::numeric_limits<real>::infinity();
  real invert_elevation_ = 0;
  real wall_perimeter_rate_ = 2;
};

/// A CrossSection tabulated on N uniform depth nodes over [0, d_max], for O(1) queries.
///
/// On each node interval B is linear in d and A, I1 are its exact integrals (dA/dd = B,
/// dI1/dd = A hold exactly inside every interval), anchored to the exact A and I1 at the left
/// node. B on an interval is the exact B where that is linear there (always for rectangles and
/// trapezoids, which are so represented exactly up to rounding); on an interval that holds a
/// survey breakpoint it is the linear function with the same integrals of B and (hi - eta) B as
/// the exact one (its L2 projection), so A and I1 stay exact at both nodes and errors do not
/// build up along the table. If that line would go negative at the left node (a sharp widening
/// near the right node), it is replaced by the line from 0 that still conserves the area; I1
/// then steps by O(h^2 x the widening) at that node. B may thus jump slightly at nodes; P is
/// interpolated linearly between exact node values.
/// Beyond d_max: vertical walls at the top width reached at d_max (A grows linearly, P by 2 per
/// unit depth). depth_of_area is the exact inverse of the tabulated A: a uniform table over
/// sqrt(A) gives the node interval (a step or two for prismatic shapes), then a quadratic.
class SectionTable {
 public:
  static constexpr std::size_t default_nodes = 1024;

  /// d_max > 0 (e.g. 4x the largest expected depth), nodes >= 2.
  SectionTable(const CrossSection& section, real d_max, std::size_t nodes = default_nodes);

  real area(real d) const noexcept {
    const Interval& c = cell(d);
    return area_at(c.A, c.B, c.dB, d);
  }
  real top_width(real d) const noexcept {
    const Interval& c = cell(d);
    return width_at(c.B, c.dB, d);
  }
  real wetted_perimeter(real d) const noexcept {
    const Interval& c = cell(d);
    return perimeter_at(c.P, c.dP, d);
  }
  real hydraulic_radius(real d) const noexcept {
    const Interval& c = cell(d);
    const real A = area_at(c.A, c.B, c.dB, d), P = perimeter_at(c.P, c.dP, d);
    return P > 0 ? A / P : real(0);
  }
  real thrust(real d) const noexcept {
    const Interval& c = cell(d);
    return thrust_at(c.I1, c.A, c.B, c.dB, d);
  }
  real depth_of_area(real A) const noexcept;

  /// The same queries a batch of particles at a time (the 1D state of a block of particles):
  /// each lane's node interval is found as above, the arithmetic runs on the batch, the same
  /// operations lane by lane (values within an ulp or two where the compiler fuses a multiply
  /// and an add differently; tests/swe1d/test_cross_section).
  real_batch depth_of_area(const real_batch& A) const noexcept;
  struct Geometry {
    real_batch B, A, P, I1;  ///< top width, area, wetted perimeter, thrust (first moment of area)
  };
  Geometry geometry(const real_batch& d) const noexcept;

  real max_depth() const noexcept { return d_max_; }
  std::size_t nodes() const noexcept { return last_ + 1; }
  /// The same table value for value (two stations of one shape, whatever their inverts).
  bool same_as(const SectionTable& other) const noexcept;

 private:
  // One node interval, from its left node: values there and slopes (one cache line or so).
  struct Interval {
    real d, A, B, dB, I1, P, dP;
  };
  /// An interval's geometry at offset u into it, from its left node's values: for one depth
  /// or a batch of them (each lane its own interval's values), the same formulas.
  template <class T>
  static T area_at(const T& A, const T& B, const T& dB, const T& u) noexcept {
    return A + u * (B + T(0.5) * dB * u);
  }
  template <class T>
  static T width_at(const T& B, const T& dB, const T& u) noexcept {
    return B + dB * u;
  }
  template <class T>
  static T perimeter_at(const T& P, const T& dP, const T& u) noexcept {
    return P + dP * u;
  }
  template <class T>
  static T thrust_at(const T& I1, const T& A, const T& B, const T& dB, const T& u) noexcept {
    return I1 + u * (A + u * (T(0.5) * B + dB * u * (T(1) / T(6))));
  }
  /// The interval holding area A > 0 (q = sqrt(A) / bin width: its bin).
  std::size_t area_interval(real A, real q) const noexcept;
  // Interval holding d (the extrapolation interval past d_max); d becomes the offset in it.
  const Interval& cell(real& d) const noexcept {
    d = d > 0 ? d : (d == d ? real(0) : d);  // negative -> 0, NaN kept (lands in the last cell)
    const real x = d * inv_step_;
    const Interval& c = cells_[x < real(last_) ? static_cast<std::size_t>(x) : last_];
    d -= c.d;
    return c;
  }

  std::vector<Interval> cells_;       ///< last_ intervals + the extrapolation past d_max
  std::vector<std::uint32_t> first_;  ///< first_[k]: last cell with A <= (k w)^2, w = sqrt(A(d_max)) / bins
  std::size_t last_ = 0;
  real d_max_ = 0, inv_step_ = 0, inv_bin_ = 0;
};

/// Station k of the series and the weight t of station k + 1 at some chainage.
struct SectionBlend {
  std::uint32_t k;
  real t;
};

/// Cross-sections at stations along the chainage; geometry at equal depth is blended linearly
/// in s: A(s, d) = (1 - t) A_k(d) + t A_{k+1}(d), the same for B, P, I1 and the invert
/// elevation. Outside [s_0, s_last] the end stations hold; one station makes a prismatic
/// channel. Each station is tabulated (SectionTable) with the same d_max and nodes.
class StationSeries {
 public:
  struct Station {
    real chainage;         ///< s_k (m), strictly increasing
    CrossSection section;  ///< shape; depths from its invert
    real invert;           ///< invert (bed) elevation z_k (m)
  };

  StationSeries(const std::vector<Station>& stations, real d_max,
                std::size_t nodes = SectionTable::default_nodes);

  std::size_t station_count() const noexcept { return chainage_.size(); }
  real chainage(std::size_t k) const noexcept { return chainage_[k]; }
  const SectionTable& table(std::size_t k) const noexcept { return tables_[k]; }

  /// O(log stations); callers cache it per particle.
  SectionBlend blend_at(real s) const noexcept;
  /// Whether the geometry at b is station k's alone: at a station, or between two of the same
  /// shape (a reach of one section whose invert slopes; only the invert is blended there, and
  /// each query takes one table's lookup instead of two).
  bool one_table(const SectionBlend& b) const noexcept { return b.t == 0 || (same_shape_[b.k] != 0 && b.t == b.t); }

  /// Bed (invert) elevation (m).
  real invert(const SectionBlend& b) const noexcept {
    return b.t == 0 ? invert_[b.k] : (1 - b.t) * invert_[b.k] + b.t * invert_[b.k + 1];
  }
  real area(const SectionBlend& b, real d) const noexcept {
    return mix(b, [d](const SectionTable& q) { return q.area(d); });
  }
  real top_width(const SectionBlend& b, real d) const noexcept {
    return mix(b, [d](const SectionTable& q) { return q.top_width(d); });
  }
  real wetted_perimeter(const SectionBlend& b, real d) const noexcept {
    return mix(b, [d](const SectionTable& q) { return q.wetted_perimeter(d); });
  }
  real hydraulic_radius(const SectionBlend& b, real d) const noexcept {
    const real P = wetted_perimeter(b, d);
    return P > 0 ? area(b, d) / P : real(0);
  }
  real thrust(const SectionBlend& b, real d) const noexcept {
    return mix(b, [d](const SectionTable& q) { return q.thrust(d); });
  }
  /// Inverse of the blended area: safeguarded Newton (B as derivative, bisection fallback)
  /// from the blend of the two stations' inverses, which also bracket the root; 1e-12 relative.
  real depth_of_area(const SectionBlend& b, real A) const noexcept;

 private:
  template <class F>
  real mix(const SectionBlend& b, F value) const noexcept {
    const real at_k = value(tables_[b.k]);
    return one_table(b) ? at_k : (1 - b.t) * at_k + b.t * value(tables_[b.k + 1]);
  }
  std::vector<real> chainage_;
  std::vector<real> invert_;         ///< per table (a lone station is stored twice)
  std::vector<SectionTable> tables_;  ///< at least 2, so k + 1 is always a valid index
  std::vector<std::uint8_t> same_shape_;  ///< per table k: tables k and k + 1 are the same (SectionTable::same_as)
};

}  // namespace sphswe::swe1d

#include "sphswe/swe1d/cross_section.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>

#include "sphswe/core/error.hpp"

namespace sphswe::swe1d {

namespace {

// Offset u into a piece (or table cell) where the area has grown by dA: u (B + dB u / 2) = dA,
// solved in the form that stays accurate when dB ~ 0 and finite when B = 0 (V-shaped invert).
// For one area or a batch of them (SectionTable::depth_of_area's two forms).
template <class T>
T quadratic_offset(const T& B, const T& dB, const T& dA) noexcept {
  T den;
  if constexpr (std::is_same_v<T, real>) den = B + std::sqrt(std::max(B * B + T(2) * dB * dA, T(0)));
  else den = B + xsimd::sqrt(xsimd::max(B * B + T(2) * dB * dA, T(0)));
  return select(den > T(0), T(2) * dA / den, T(0));
}

// The exact surveyed geometry at depth d above the invert (z relative to the invert), with the
// right-limit rates dB/dd, dP/dd. Per segment, the wet part is a triangle (partly wet) or a
// trapezoid (fully wet) of depth D(y) = d - z(y): A = int D dy, I1 = int D^2 / 2 dy.
CrossSection::Piece survey_at(const std::vector<std::array<real, 2>>& yz, real d) noexcept {
  CrossSection::Piece g{d, 0, 0, 0, 0, 0, 0};
  for (std::size_t k = 0; k + 1 < yz.size(); ++k) {
    const real za = yz[k][1], zb = yz[k + 1][1];
    const real lo = std::min(za, zb), hi = std::max(za, zb);
    const real w = yz[k + 1][0] - yz[k][0], len = std::hypot(w, hi - lo);
    if (d < lo) continue;
    if (d < hi) {  // partly wet: a triangle of depth d - lo
      const real rise = hi - lo, f = (d - lo) / rise, dw = d - lo;
      g.B += w * f;
      g.dB += w / rise;
      g.A += w * f * dw / 2;
      g.I1 += w * f * dw * dw / 6;
      g.P += len * f;
      g.dP += len / rise;
    } else {  // fully wet (a flat segment counts as soon as the water reaches it)
      const real Da = d - za, Db = d - zb;
      g.B += w;
      g.A += w * (Da + Db) / 2;
      g.I1 += w * (Da * Da + Da * Db + Db * Db) / 6;
      g.P += len;
    }
  }
  for (const real z_end : {yz.front()[1], yz.back()[1]}) {  // vertical walls above the ends
    if (d >= z_end) {
      g.P += d - z_end;
      g.dP += 1;
    }
  }
  return g;
}

}  // namespace

CrossSection CrossSection::rectangular(real bottom_width, bool smooth_walls) {
  if (!(std::isfinite(bottom_width) && bottom_width > 0))
    throw InputError("rectangular cross-section: bottom width must be a finite number > 0, got " + number_text(bottom_width));
  CrossSection c;
  c.kind_ = Kind::rectangular;
  c.wall_perimeter_rate_ = smooth_walls ? 0 : 2;
  c.pieces_ = {{0, 0, bottom_width, 0, 0, bottom_width, c.wall_perimeter_rate_}};
  return c;
}

CrossSection CrossSection::trapezoidal(real bottom_width, real side_slope_left, real side_slope_right) {
  auto check = [](real v, const char* what) {
    if (!(std::isfinite(v) && v >= 0))
      throw InputError(std::string("trapezoidal cross-section: ") + what + " must be a finite number >= 0, got " + number_text(v));
  };
  check(bottom_width, "bottom width");
  check(side_slope_left, "left side slope (horizontal per vertical)");
  check(side_slope_right, "right side slope (horizontal per vertical)");
  if (bottom_width == 0 && side_slope_left == 0 && side_slope_right == 0)
    throw InputError("trapezoidal cross-section: bottom width and both side slopes are 0 (no channel)");
  CrossSection c;
  c.kind_ = Kind::trapezoidal;
  const real perimeter_rate = std::sqrt(1 + side_slope_left * side_slope_left) + std::sqrt(1 + side_slope_right * side_slope_right);
  c.pieces_ = {{0, 0, bottom_width, side_slope_left + side_slope_right, 0, bottom_width, perimeter_rate}};
  return c;
}

CrossSection CrossSection::surveyed(std::vector<std::array<real, 2>> yz) {
  if (yz.size() < 3)
    throw InputError("surveyed cross-section: needs at least 3 (y, z) points, got " + std::to_string(yz.size()));
  for (std::size_t k = 0; k < yz.size(); ++k) {
    if (!std::isfinite(yz[k][0]) || !std::isfinite(yz[k][1]))
      throw InputError("surveyed cross-section: point " + std::to_string(k) + " (y = " + number_text(yz[k][0]) +
                       ", z = " + number_text(yz[k][1]) + ") is not finite");
    if (k > 0 && !(yz[k][0] > yz[k - 1][0]))
      throw InputError("surveyed cross-section: y must increase strictly across the section, but point " +
                       std::to_string(k) + " has y = " + number_text(yz[k][0]) + " after y = " + number_text(yz[k - 1][0]) +
                       " at point " + std::to_string(k - 1));
  }
  CrossSection c;
  c.kind_ = Kind::surveyed;
  // Work with heights above the invert, so small depths keep full precision at any datum.
  c.invert_elevation_ = std::min_element(yz.begin(), yz.end(), [](const auto& a, const auto& b) { return a[1] < b[1]; })->at(1);
  std::vector<real> breaks;
  for (auto& p : yz) {
    p[1] -= c.invert_elevation_;
    breaks.push_back(p[1]);
  }
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  // Between consecutive bed heights every segment is dry, partly or fully wet throughout, so B
  // and P are linear there: one exact piece per height (O(points x heights) to build).
  for (const real d : breaks) c.pieces_.push_back(survey_at(yz, d));
  c.bank_top_depth_ = std::min(yz.front()[1], yz.back()[1]);
  return c;
}

std::size_t CrossSection::piece_at_depth(real d) const noexcept {
  if (pieces_.size() == 1) return 0;
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), d, [](real x, const Piece& p) { return x < p.d; });
  return it == pieces_.begin() ? 0 : static_cast<std::size_t>(it - pieces_.begin()) - 1;
}

real CrossSection::area(real d) const noexcept {
  if (!(d > 0)) return d == d ? real(0) : d;
  const Piece& p = pieces_[piece_at_depth(d)];
  const real u = d - p.d;
  return p.A + u * (p.B + real(0.5) * p.dB * u);
}

real CrossSection::top_width(real d) const noexcept {
  d = d > 0 ? d : (d == d ? real(0) : d);
  const Piece& p = pieces_[piece_at_depth(d)];
  return p.B + p.dB * (d - p.d);
}

real CrossSection::wetted_perimeter(real d) const noexcept {
  d = d > 0 ? d : (d == d ? real(0) : d);
  const Piece& p = pieces_[piece_at_depth(d)];
  return p.P + p.dP * (d - p.d);
}

real CrossSection::hydraulic_radius(real d) const noexcept {
  const real P = wetted_perimeter(d);
  return P > 0 ? area(d) / P : real(0);
}

real CrossSection::thrust(real d) const noexcept {
  if (!(d > 0)) return d == d ? real(0) : d;
  const Piece& p = pieces_[piece_at_depth(d)];
  const real u = d - p.d;
  return p.I1 + u * (p.A + u * (real(0.5) * p.B + p.dB * u / 6));
}

real CrossSection::depth_of_area(real A) const noexcept {
  if (!(A > 0)) return A == A ? real(0) : A;
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), A, [](real a, const Piece& p) { return a < p.A; });
  const Piece& p = *(it == pieces_.begin() ? it : it - 1);
  return p.d + quadratic_offset(p.B, p.dB, A - p.A);
}

std::array<real, 2> CrossSection::width_moments(real lo, real hi) const noexcept {
  lo = std::max(lo, real(0));
  real m0 = 0, m1 = 0;
  for (std::size_t j = piece_at_depth(lo); j < pieces_.size() && pieces_[j].d < hi; ++j) {
    const Piece& p = pieces_[j];
    const real a = std::max(lo, p.d), b = j + 1 < pieces_.size() ? std::min(hi, pieces_[j + 1].d) : hi;
    const real L = b - a, Ba = p.B + p.dB * (a - p.d);
    if (!(L > 0)) continue;
    const real s0 = L * (Ba + real(0.5) * p.dB * L);  // int_a^b B
    // int_a^b (hi - eta) B = (hi - b) int B + int_0^L (L - u)(Ba + dB u) du
    m1 += (hi - b) * s0 + L * L * (real(0.5) * Ba + p.dB * L / 6);
    m0 += s0;
  }
  return {m0, m1};
}

SectionTable::SectionTable(const CrossSection& section, real d_max, std::size_t nodes) {
  if (!(std::isfinite(d_max) && d_max > 0))
    throw InputError("cross-section table: maximum depth must be a finite number > 0, got " + number_text(d_max));
  if (nodes < 2 || nodes > (std::size_t{1} << 30))
    throw InputError("cross-section table: needs 2 to 2^30 depth nodes, got " + std::to_string(nodes));
  d_max_ = d_max;
  last_ = nodes - 1;
  const real step = d_max / static_cast<real>(last_);
  inv_step_ = 1 / step;
  const auto& pieces = section.pieces();
  cells_.resize(nodes);
  for (std::size_t i = 0; i < last_; ++i) {
    Interval& c = cells_[i];
    const real lo = static_cast<real>(i) * step, hi = i + 1 == last_ ? d_max : static_cast<real>(i + 1) * step;
    const real L = hi - lo;
    c.d = lo;
    c.A = section.area(lo);
    c.I1 = section.thrust(lo);
    c.P = section.wetted_perimeter(lo);
    c.dP = (section.wetted_perimeter(hi) - c.P) / L;
    // Find whether a survey breakpoint lies inside (lo, hi); if not, the exact B is linear here.
    auto next = std::upper_bound(pieces.begin(), pieces.end(), lo, [](real x, const CrossSection::Piece& p) { return x < p.d; });
    if (next == pieces.end() || !(next->d < hi)) {
      c.B = section.top_width(lo);
      c.dB = (next - 1)->dB;
      continue;
    }
    // L2 projection of B on lines over [lo, hi]: same int B and int (hi - eta) B, i.e.
    // (BL + BR) L / 2 = m0 and L^2 (BL / 3 + BR / 6) = m1.
    const auto [m0, m1] = section.width_moments(lo, hi);
    real BL = 6 * m1 / (L * L) - 2 * m0 / L, BR = 4 * m0 / L - 6 * m1 / (L * L);
    if (BL < 0) {  // keep A exact and B >= 0; I1 gives way
      BL = 0;
      BR = 2 * m0 / L;
    } else if (BR < 0) {
      BR = 0;
      BL = 2 * m0 / L;
    }
    c.B = BL;
    c.dB = (BR - BL) / L;
  }
  const Interval& before = cells_[last_ - 1];
  const real L = d_max - before.d;
  // Past d_max: vertical walls at the top width reached there (A linear, P grows by 2 per metre).
  cells_[last_] = {d_max, section.area(d_max), before.B + before.dB * L, 0, section.thrust(d_max),
                   section.wetted_perimeter(d_max), section.wall_perimeter_rate()};

  // Bins uniform in sqrt(A): about one node per bin for rectangles (A ~ d) and V shapes (A ~ d^2) alike.
  const std::size_t bins = 2 * last_;
  const real width = std::sqrt(cells_[last_].A) / static_cast<real>(bins);
  inv_bin_ = 1 / width;
  first_.assign(bins + 2, 0);
  std::size_t i = 0;
  for (std::size_t k = 0; k <= bins; ++k) {
    const real edge = static_cast<real>(k) * width;
    while (i < last_ && cells_[i + 1].A <= edge * edge) ++i;
    first_[k] = static_cast<std::uint32_t>(i);
  }
  first_[bins + 1] = static_cast<std::uint32_t>(last_);
}

std::size_t SectionTable::area_interval(real A, real q) const noexcept {
  const std::size_t bins = first_.size() - 2;
  const std::size_t k = q < static_cast<real>(bins) ? static_cast<std::size_t>(q) : bins;
  std::size_t i = first_[k];
  while (i > 0 && cells_[i].A > A) --i;  // the bin index may be off by one from rounding
  const std::size_t end = first_[k + 1];
  if (end > i + 4) {  // many nodes in one bin (a narrow channel under a wide floodplain)
    auto it = std::upper_bound(cells_.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                               cells_.begin() + static_cast<std::ptrdiff_t>(end) + 1, A,
                               [](real a, const Interval& c) { return a < c.A; });
    i = static_cast<std::size_t>(it - cells_.begin()) - 1;
  }
  while (i < last_ && cells_[i + 1].A <= A) ++i;
  return i;
}

real SectionTable::depth_of_area(real A) const noexcept {
  if (!(A > 0)) return A == A ? real(0) : A;
  const Interval& c = cells_[area_interval(A, std::sqrt(A) * inv_bin_)];
  return c.d + quadratic_offset(c.B, c.dB, A - c.A);
}

real_batch SectionTable::depth_of_area(const real_batch& A) const noexcept {
  using T = real_batch;
  alignas(64) real a[simd_width], q[simd_width], d0[simd_width], A0[simd_width], B0[simd_width], dB0[simd_width];
  A.store_aligned(a);
  (xsimd::sqrt(A) * T(inv_bin_)).store_aligned(q);
  for (std::size_t l = 0; l < simd_width; ++l) {
    const Interval& c = a[l] > 0 ? cells_[area_interval(a[l], q[l])] : cells_[0];
    d0[l] = c.d, A0[l] = c.A, B0[l] = c.B, dB0[l] = c.dB;
  }
  const T d = T::load_aligned(d0) + quadratic_offset(T::load_aligned(B0), T::load_aligned(dB0), A - T::load_aligned(A0));
  return select(A > T(0), d, select(A == A, T(0), A));  // no area: dry; NaN stays NaN
}

SectionTable::Geometry SectionTable::geometry(const real_batch& depth) const noexcept {
  using T = real_batch;
  alignas(64) real u0[simd_width], A0[simd_width], B0[simd_width], dB0[simd_width], I0[simd_width], P0[simd_width],
      dP0[simd_width];
  depth.store_aligned(u0);
  for (std::size_t l = 0; l < simd_width; ++l) {
    const Interval& c = cell(u0[l]);  // u0[l] becomes the offset into the interval
    A0[l] = c.A, B0[l] = c.B, dB0[l] = c.dB, I0[l] = c.I1, P0[l] = c.P, dP0[l] = c.dP;
  }
  const T u = T::load_aligned(u0), A = T::load_aligned(A0), B = T::load_aligned(B0), dB = T::load_aligned(dB0);
  return {width_at(B, dB, u), area_at(A, B, dB, u), perimeter_at(T::load_aligned(P0), T::load_aligned(dP0), u),
          thrust_at(T::load_aligned(I0), A, B, dB, u)};
}

StationSeries::StationSeries(const std::vector<Station>& stations, real d_max, std::size_t nodes) {
  if (stations.empty()) throw InputError("cross-section stations: at least one station is needed");
  for (std::size_t k = 0; k < stations.size(); ++k) {
    const Station& st = stations[k];
    const std::string where = "cross-section station " + std::to_string(k) + " (chainage " + number_text(st.chainage) + ")";
    if (!std::isfinite(st.chainage)) throw InputError(where + ": chainage is not finite");
    if (!std::isfinite(st.invert)) throw InputError(where + ": invert elevation " + number_text(st.invert) + " is not finite");
    if (k > 0 && !(st.chainage > stations[k - 1].chainage))
      throw InputError(where + ": chainage must increase strictly, but the previous station is at " +
                       number_text(stations[k - 1].chainage));
    chainage_.push_back(st.chainage);
    invert_.push_back(st.invert);
    tables_.emplace_back(st.section, d_max, nodes);
  }
  if (tables_.size() == 1) {  // prismatic: a twin keeps k + 1 valid for any blend
    tables_.push_back(tables_.front());
    invert_.push_back(invert_.front());
  }
  same_shape_.assign(tables_.size(), 0);
  for (std::size_t k = 0; k + 1 < tables_.size(); ++k) same_shape_[k] = tables_[k].same_as(tables_[k + 1]);
}

SectionBlend StationSeries::blend_at(real s) const noexcept {
  const std::size_t n = chainage_.size();
  if (n == 1) return {0, 0};
  if (!(s > chainage_.front())) return {0, s == s ? real(0) : s};  // NaN s -> NaN t, k + 1 valid
  if (s >= chainage_.back()) return {static_cast<std::uint32_t>(n - 1), 0};
  const auto it = std::upper_bound(chainage_.begin(), chainage_.end(), s);
  const std::size_t k = static_cast<std::size_t>(it - chainage_.begin()) - 1;
  return {static_cast<std::uint32_t>(k), (s - chainage_[k]) / (chainage_[k + 1] - chainage_[k])};
}

bool SectionTable::same_as(const SectionTable& other) const noexcept {
  const auto same_interval = [](const Interval& a, const Interval& b) {
    return a.d == b.d && a.A == b.A && a.B == b.B && a.dB == b.dB && a.I1 == b.I1 && a.P == b.P && a.dP == b.dP;
  };
  return last_ == other.last_ && d_max_ == other.d_max_ && inv_step_ == other.inv_step_ && inv_bin_ == other.inv_bin_ &&
         first_ == other.first_ && std::equal(cells_.begin(), cells_.end(), other.cells_.begin(), other.cells_.end(), same_interval);
}

real StationSeries::depth_of_area(const SectionBlend& b, real A) const noexcept {
  const SectionTable& p = tables_[b.k];
  if (one_table(b)) return p.depth_of_area(A);
  if (!(A > 0)) return A == A ? real(0) : A;
  if (b.t != b.t) return b.t;
  // Each station's own inverse brackets the root: at the smaller one both areas are <= A.
  const real d0 = p.depth_of_area(A), d1 = tables_[b.k + 1].depth_of_area(A);
  real lo = std::min(d0, d1), hi = std::max(d0, d1);
  real d = (1 - b.t) * d0 + b.t * d1;
  if (!(hi > lo)) return lo;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const real f = area(b, d) - A;
    if (f == 0) return d;
    (f < 0 ? lo : hi) = d;
    const real B = top_width(b, d);
    if (B > 0 && std::abs(f) <= real(1e-15) * B * d) return d - f / B;  // converged (quadratically)
    real next = B > 0 ? d - f / B : lo;
    if (!(next > lo && next < hi)) next = real(0.5) * (lo + hi);  // Newton left the bracket: bisect
    if (hi - lo <= real(1e-15) * hi) return next;
    d = next;
  }
  return d;
}

}  // namespace sphswe::swe1d

#pragma once
// Internal to engine/geometry. Per-edge exact operations shared by Outline and Domain's edge
// index (so both give bit-identical answers), and outlines approximated by closed polylines
// (arcs sampled every 2 degrees) for the approximate self-intersection and island/overlap
// checks; the exact geometry (areas, containment, distances) never goes through the polylines.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "sphswe/geometry/outline.hpp"

namespace sphswe::geometry::detail {

/// Calls f(m) for every angle offset + m step strictly inside the arc's angle range, ascending.
template <class F>
void for_each_angle(const Edge& e, real offset, real step, F&& f) {
  const real lo = std::min(e.start_angle, e.start_angle + e.sweep);
  const real hi = std::max(e.start_angle, e.start_angle + e.sweep);
  for (long m = long(std::floor((lo - offset) / step)); offset + m * step < hi; ++m)
    if (offset + m * step > lo) f(m);
}

/// Calls f(x) for each y-monotone piece of the edge whose end points lie on opposite sides of the
/// line y (half-open: an end point counts as above when its y > the line's), with x the piece's
/// crossing. Segments are one piece; arcs are split at their top and bottom, with end point y
/// values taken from the vertices so neighbouring edges agree.
template <class F>
void for_each_crossing(const Edge& e, real y, F&& f) {
  if (!e.arc) {
    if ((e.a[1] > y) != (e.b[1] > y)) f(e.a[0] + (y - e.a[1]) * (e.b[0] - e.a[0]) / (e.b[1] - e.a[1]));
    return;
  }
  constexpr real pi = std::numbers::pi;
  const real dy = y - e.centre[1];
  const real half_chord = std::sqrt(std::max(real(0), (e.radius - dy) * (e.radius + dy)));
  std::array<real, 4> split_angle{};
  std::array<real, 4> split_y{};
  std::size_t splits = 0;
  for_each_angle(e, pi / 2, pi, [&](long m) {
    split_angle[splits] = pi / 2 + m * pi;
    split_y[splits] = e.centre[1] + (m % 2 == 0 ? e.radius : -e.radius);
    ++splits;
  });
  if (e.sweep < 0) {
    std::reverse(split_angle.begin(), split_angle.begin() + splits);
    std::reverse(split_y.begin(), split_y.begin() + splits);
  }
  real angle0 = e.start_angle, y0 = e.a[1];
  for (std::size_t s = 0; s <= splits; ++s) {
    const real angle1 = s < splits ? split_angle[s] : e.start_angle + e.sweep;
    const real y1 = s < splits ? split_y[s] : e.b[1];
    if ((y0 > y) != (y1 > y)) f(std::cos((angle0 + angle1) / 2) > 0 ? e.centre[0] + half_chord : e.centre[0] - half_chord);
    angle0 = angle1;
    y0 = y1;
  }
}

/// Exact bounding box of one edge (arcs include the quarter points they pass).
std::array<Point, 2> edge_box(const Edge& e) noexcept;

/// Closest point of one edge: `end` is -1 in its interior, 0 / 1 at its start / end vertex.
struct EdgeClosest {
  Point point;
  real t;
  int end;
  real distance;
};
EdgeClosest closest_on_edge(const Edge& e, Point p) noexcept;

/// Outline::nearest's answer given the closest edge and its closest point (the normal rules).
Outline::Nearest finish_nearest(const Outline& o, Point p, std::size_t edge, const EdgeClosest& c) noexcept;

/// Closed polyline: piece i runs from points[i] to points[(i + 1) % size], carrying edge[i].
struct Polyline {
  std::vector<Point> points;
  std::vector<std::size_t> edge;
};

Polyline sample(const std::vector<Edge>& edges);

/// Closed segments [a, b] and [c, d] share at least one point.
bool segments_touch(Point a, Point b, Point c, Point d) noexcept;

struct Crossing {
  std::size_t piece_a, piece_b;
  Point where;
};
/// First pair of touching pieces, one of `a` and one of `b` (same polyline if `same`: then
/// neighbouring pieces and pieces of the same edge are skipped).
std::optional<Crossing> first_crossing(const Polyline& a, const Polyline& b, bool same);

std::string point_text(Point p);

}  // namespace sphswe::geometry::detail

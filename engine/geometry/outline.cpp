#include "sphswe/geometry/outline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "sampled_outline.hpp"
#include "sphswe/core/error.hpp"

namespace sphswe::geometry {

using detail::point_text;
using detail::for_each_angle;

namespace {

constexpr real pi = std::numbers::pi;

Point sub(Point a, Point b) noexcept { return {a[0] - b[0], a[1] - b[1]}; }
real dot(Point a, Point b) noexcept { return a[0] * b[0] + a[1] * b[1]; }
real cross(Point a, Point b) noexcept { return a[0] * b[1] - a[1] * b[0]; }
real norm(Point a) noexcept { return std::hypot(a[0], a[1]); }
Point left(Point t) noexcept { return {-t[1], t[0]}; }
Point scaled(Point a, real s) noexcept { return {a[0] * s, a[1] * s}; }

std::string edge_name(std::size_t k, std::size_t n) {
  return "edge " + std::to_string(k) + " (vertex " + std::to_string(k) + " -> " + std::to_string((k + 1) % n) + ")";
}

// Point of the circle at the quarter angle m pi / 2, exactly (no cos/sin rounding).
Point quarter_point(const Edge& e, long m) noexcept {
  switch (((m % 4) + 4) % 4) {
    case 0: return {e.centre[0] + e.radius, e.centre[1]};
    case 1: return {e.centre[0], e.centre[1] + e.radius};
    case 2: return {e.centre[0] - e.radius, e.centre[1]};
    default: return {e.centre[0], e.centre[1] - e.radius};
  }
}

}  // namespace

real Edge::length() const noexcept { return arc ? radius * std::abs(sweep) : norm(sub(b, a)); }

Point Edge::at(real t) const noexcept {
  if (!arc) return {(1 - t) * a[0] + t * b[0], (1 - t) * a[1] + t * b[1]};
  const real angle = start_angle + t * sweep;
  return {centre[0] + radius * std::cos(angle), centre[1] + radius * std::sin(angle)};
}

Point Edge::tangent(real t) const noexcept {
  if (!arc) {
    const Point d = sub(b, a);
    return scaled(d, 1 / norm(d));
  }
  const real angle = start_angle + t * sweep, s = sweep > 0 ? 1 : -1;
  return {-s * std::sin(angle), s * std::cos(angle)};
}

Outline::Outline(std::vector<Point> vertices, std::vector<ArcSpec> arcs) {
  const std::size_t n = vertices.size();
  if (n < 2 || (n < 3 && arcs.empty()))
    throw InputError("outline: needs at least 3 vertices (or 2 with an arc), got " + std::to_string(n));
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(vertices[k][0]) || !std::isfinite(vertices[k][1]))
      throw InputError("outline: vertex " + std::to_string(k) + " " + point_text(vertices[k]) + " is not finite");

  std::vector<const ArcSpec*> arc_of(n, nullptr);
  for (const ArcSpec& spec : arcs) {
    if (spec.edge >= n)
      throw InputError("outline: arc on edge " + std::to_string(spec.edge) + ", but the outline has only " +
                       std::to_string(n) + " edges (0 to " + std::to_string(n - 1) + ")");
    if (arc_of[spec.edge]) throw InputError("outline: " + edge_name(spec.edge, n) + " is given as an arc twice");
    if (!std::isfinite(spec.centre[0]) || !std::isfinite(spec.centre[1]))
      throw InputError("outline: " + edge_name(spec.edge, n) + ": arc centre " + point_text(spec.centre) + " is not finite");
    arc_of[spec.edge] = &spec;
  }

  Point lo = vertices[0], hi = vertices[0];
  for (const Point& v : vertices)
    for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], v[d]), hi[d] = std::max(hi[d], v[d]);
  const real vertex_scale = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t j = (k + 1) % n;
    if (norm(sub(vertices[j], vertices[k])) <= 1e-12 * vertex_scale)
      throw InputError("outline: vertices " + std::to_string(k) + " and " + std::to_string(j) + " coincide at " +
                       point_text(vertices[k]) + " (" + edge_name(k, n) + " has zero length)");
  }

  edges_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    Edge& e = edges_[k];
    e.a = vertices[k];
    e.b = vertices[(k + 1) % n];
    if (!arc_of[k]) continue;
    e.arc = true;
    e.centre = arc_of[k]->centre;
    const real ra = norm(sub(e.a, e.centre)), rb = norm(sub(e.b, e.centre));
    if (!(std::abs(ra - rb) <= 1e-6 * std::max(ra, rb)) || ra == 0)
      throw InputError("outline: " + edge_name(k, n) + " is an arc around " + point_text(e.centre) +
                       " but its end points are at distances " + number_text(ra) + " and " + number_text(rb) +
                       " from the centre; they must be equal (relative 1e-6) and > 0");
    e.radius = ra;
    e.start_angle = std::atan2(e.a[1] - e.centre[1], e.a[0] - e.centre[0]);
    real sweep = std::atan2(e.b[1] - e.centre[1], e.b[0] - e.centre[0]) - e.start_angle;
    if (arc_of[k]->ccw) {
      while (sweep <= 0) sweep += 2 * pi;
      while (sweep > 2 * pi) sweep -= 2 * pi;
    } else {
      while (sweep >= 0) sweep -= 2 * pi;
      while (sweep < -2 * pi) sweep += 2 * pi;
    }
    e.sweep = sweep;
  }

  // Exact bounding box: vertices plus the quarter points arcs pass through.
  bounding_box_ = {lo, hi};
  for (const Edge& e : edges_) {
    if (!e.arc) continue;
    for_each_angle(e, 0, pi / 2, [&](long m) {
      const Point q = quarter_point(e, m);
      for (int d = 0; d < 2; ++d)
        bounding_box_[0][d] = std::min(bounding_box_[0][d], q[d]), bounding_box_[1][d] = std::max(bounding_box_[1][d], q[d]);
    });
  }

  // Green's theorem, relative to vertex 0 so far-off coordinates do not cancel:
  // A = 1/2 sum int (x dy - y dx); for an arc that integral is r^2 sweep + r (cx dsin - cy dcos).
  const Point o = vertices[0];
  real twice_area = 0;
  for (const Edge& e : edges_) {
    if (!e.arc) {
      twice_area += cross(sub(e.a, o), sub(e.b, o));
      continue;
    }
    const Point c = sub(e.centre, o);
    const real t0 = e.start_angle, t1 = e.start_angle + e.sweep;
    twice_area += e.radius * e.radius * e.sweep +
                  e.radius * (c[0] * (std::sin(t1) - std::sin(t0)) - c[1] * (std::cos(t1) - std::cos(t0)));
  }
  signed_area_ = twice_area / 2;
  const real extent = std::max(bounding_box_[1][0] - bounding_box_[0][0], bounding_box_[1][1] - bounding_box_[0][1]);
  if (!(std::abs(signed_area_) > 1e-12 * extent * extent))
    throw InputError("outline: encloses zero area (signed area " + number_text(signed_area_) +
                     "); its edges retrace each other or all vertices are collinear");
  orientation_ = signed_area_ > 0 ? 1 : -1;

  // A zero angle between consecutive edges folds the curve back onto itself.
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t j = (k + 1) % n;
    const Point t1 = edges_[k].tangent(1), t2 = edges_[j].tangent(0);
    if (dot(t1, t2) < 0 && std::abs(cross(t1, t2)) < 1e-12)
      throw InputError("outline: " + edge_name(k, n) + " and " + edge_name(j, n) + " fold back onto each other at vertex " +
                       std::to_string(j) + " " + point_text(vertices[j]));
  }

  const detail::Polyline line = detail::sample(edges_);
  if (const auto hit = detail::first_crossing(line, line, true)) {
    const std::size_t e1 = line.edge[hit->piece_a], e2 = line.edge[hit->piece_b];
    const bool approximate = edges_[e1].arc || edges_[e2].arc;
    throw InputError("outline: self-intersection: " + edge_name(std::min(e1, e2), n) + " and " +
                     edge_name(std::max(e1, e2), n) + " cross or touch " + (approximate ? "near " : "at ") +
                     point_text(hit->where));
  }
}

bool Outline::contains(Point p) const noexcept {
  // Crossing number for the ray from p towards +x. Each y-monotone piece counts when its end
  // points are on opposite sides of y = p.y (half-open, so shared end points count once); arcs
  // are split at their top and bottom, with the exact circle giving the crossing x.
  bool inside = false;
  for (const Edge& e : edges_)
    detail::for_each_crossing(e, p[1], [&](real x) {
      if (p[0] < x) inside = !inside;
    });
  return inside;
}

Outline::Nearest Outline::nearest(Point p) const noexcept {
  std::size_t best_edge = 0;
  detail::EdgeClosest best{p, 0, -1, std::numeric_limits<real>::infinity()};
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const detail::EdgeClosest c = detail::closest_on_edge(edges_[k], p);
    if (c.distance < best.distance) best = c, best_edge = k;
  }
  return detail::finish_nearest(*this, p, best_edge, best);
}

namespace detail {

std::array<Point, 2> edge_box(const Edge& e) noexcept {
  std::array<Point, 2> box{Point{std::min(e.a[0], e.b[0]), std::min(e.a[1], e.b[1])},
                           Point{std::max(e.a[0], e.b[0]), std::max(e.a[1], e.b[1])}};
  if (e.arc)
    for_each_angle(e, 0, pi / 2, [&](long m) {
      const Point q = quarter_point(e, m);
      for (int d = 0; d < 2; ++d) box[0][d] = std::min(box[0][d], q[d]), box[1][d] = std::max(box[1][d], q[d]);
    });
  return box;
}

EdgeClosest closest_on_edge(const Edge& e, Point p) noexcept {
  Point q;
  real t;
  int end = -1;
  if (!e.arc) {
    const Point d = sub(e.b, e.a);
    t = dot(sub(p, e.a), d) / dot(d, d);
    if (t <= 0) t = 0, end = 0, q = e.a;
    else if (t >= 1) t = 1, end = 1, q = e.b;
    else q = {e.a[0] + t * d[0], e.a[1] + t * d[1]};
  } else {
    const Point r = sub(p, e.centre);
    const real rn = norm(r);
    real along = (std::atan2(r[1], r[0]) - e.start_angle) * (e.sweep > 0 ? 1 : -1);
    along -= 2 * pi * std::floor(along / (2 * pi));
    if (rn == 0) {  // the centre: every point of the arc is as near; take its middle
      t = 0.5, q = e.at(t);
    } else if (along < std::abs(e.sweep)) {
      t = along / std::abs(e.sweep);
      q = {e.centre[0] + r[0] * (e.radius / rn), e.centre[1] + r[1] * (e.radius / rn)};
      if (t == 0) end = 0, q = e.a;
    } else {
      t = norm(sub(p, e.a)) <= norm(sub(p, e.b)) ? 0 : 1;
      end = int(t);
      q = t == 0 ? e.a : e.b;
    }
  }
  return {q, t, end, norm(sub(p, q))};
}

Outline::Nearest finish_nearest(const Outline& o, Point p, std::size_t edge, const EdgeClosest& c) noexcept {
  const auto& edges = o.edges();
  const std::size_t n = edges.size();
  const real orientation = o.signed_area() > 0 ? 1 : -1;
  Outline::Nearest best{c.point, {0, 0}, c.distance, edge};
  if (c.end < 0) {
    best.normal = scaled(left(edges[edge].tangent(c.t)), orientation);
    return best;
  }
  // At a vertex: the distance gradient, turned inside using the two edges' inward normals
  // (p lies in the cone of the outward normals if outside, of the inward normals if inside).
  const std::size_t v = (edge + std::size_t(c.end)) % n;
  const std::size_t prev = (v + n - 1) % n;
  const Point n1 = scaled(left(edges[prev].tangent(1)), orientation);
  const Point n2 = scaled(left(edges[v].tangent(0)), orientation);
  const Point bisector{n1[0] + n2[0], n1[1] + n2[1]};
  const real bn = norm(bisector);
  const auto box = o.bounding_box();
  const real scale = std::max(box[1][0] - box[0][0], box[1][1] - box[0][1]);
  if (best.distance <= 1e-14 * scale) {
    best.normal = bn > 1e-9 ? scaled(bisector, 1 / bn) : n1;
    return best;
  }
  const Point dir = scaled(sub(p, best.point), 1 / best.distance);
  const bool inside = bn > 1e-9 ? dot(dir, bisector) >= 0 : o.contains(p);
  best.normal = inside ? dir : scaled(dir, -1);
  return best;
}

}  // namespace detail

}  // namespace sphswe::geometry

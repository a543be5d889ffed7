#include "sampled_outline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "sphswe/core/error.hpp"

namespace sphswe::geometry::detail {

std::string point_text(Point p) {
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "(" + std::string.
  std::string text(1, '(');
  text += number_text(p[0]);
  text += ", ";
  text += number_text(p[1]);
  text += ')';
  return text;
}

Polyline sample(const std::vector<Edge>& edges) {
  // 2 degrees: the chord sags by 1.5e-4 of the radius, so only walls closer than that to an arc
  // (on its concave side) can be reported as crossing it.
  constexpr real step = std::numbers::pi / 90;
  Polyline line;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const Edge& e = edges[k];
    const std::size_t pieces = e.arc ? std::max<std::size_t>(4, std::size_t(std::ceil(std::abs(e.sweep) / step))) : 1;
    line.points.push_back(e.a);
    line.edge.push_back(k);
    for (std::size_t i = 1; i < pieces; ++i) {
      line.points.push_back(e.at(real(i) / real(pieces)));
      line.edge.push_back(k);
    }
  }
  return line;
}

namespace {

real orient(Point a, Point b, Point c) noexcept {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

// c on [a, b] given that a, b, c are collinear.
bool within(Point a, Point b, Point c) noexcept {
  return std::min(a[0], b[0]) <= c[0] && c[0] <= std::max(a[0], b[0]) && std::min(a[1], b[1]) <= c[1] &&
         c[1] <= std::max(a[1], b[1]);
}

int sign(real x) noexcept { return (x > 0) - (x < 0); }

}  // namespace

bool segments_touch(Point a, Point b, Point c, Point d) noexcept {
  const real o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (sign(o1) * sign(o2) < 0 && sign(o3) * sign(o4) < 0) return true;
  return (o1 == 0 && within(a, b, c)) || (o2 == 0 && within(a, b, d)) || (o3 == 0 && within(c, d, a)) ||
         (o4 == 0 && within(c, d, b));
}

namespace {

Point touch_point(Point a, Point b, Point c, Point d) noexcept {
  const real o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o3 != o4) {
    const real f = o3 / (o3 - o4);
    if (f >= 0 && f <= 1) return {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])};
  }
  return a;
}

struct Box {
  real x0, x1, y0, y1;  // x: the sweep axis, y: the other
  std::size_t piece;
  bool from_b;
};

}  // namespace

std::optional<Crossing> first_crossing(const Polyline& a, const Polyline& b, bool same) {
  // Sweep along the longer side of the joint box (a river running north-south is swept in y,
  // where few of its pieces overlap): only pieces whose ranges overlap on both axes are tested.
  const auto piece = [](const Polyline& l, std::size_t i) {
    return std::pair{l.points[i], l.points[(i + 1) % l.points.size()]};
  };
  Point lo{std::numeric_limits<real>::infinity(), std::numeric_limits<real>::infinity()};
  Point hi{-lo[0], -lo[1]};
  for (const Polyline* l : {&a, &b})
    for (const Point& p : l->points)
      for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
  const int s = hi[1] - lo[1] > hi[0] - lo[0] ? 1 : 0, o = 1 - s;  // sweep axis, other axis
  std::vector<Box> boxes;
  const auto add = [&](const Polyline& l, bool from_b) {
    for (std::size_t i = 0; i < l.points.size(); ++i) {
      const auto [p, q] = piece(l, i);
      boxes.push_back({std::min(p[s], q[s]), std::max(p[s], q[s]), std::min(p[o], q[o]), std::max(p[o], q[o]), i, from_b});
    }
  };
  add(a, false);
  if (!same) add(b, true);
  std::sort(boxes.begin(), boxes.end(), [](const Box& l, const Box& r) {
    return l.x0 < r.x0 || (l.x0 == r.x0 && (l.from_b < r.from_b || (l.from_b == r.from_b && l.piece < r.piece)));
  });
  const std::size_t n = a.points.size();
  std::vector<const Box*> active;
  for (const Box& box : boxes) {
    std::erase_if(active, [&](const Box* other) { return other->x1 < box.x0; });
    for (const Box* other : active) {
      if (!same && other->from_b == box.from_b) continue;
      if (other->y1 < box.y0 || box.y1 < other->y0) continue;
      const Box& pa = box.from_b ? *other : box;
      const Box& pb = box.from_b ? box : *other;
      if (same) {
        const std::size_t i = pa.piece, j = pb.piece;
        if ((i + 1) % n == j || (j + 1) % n == i || i == j) continue;
        if (a.edge[i] == a.edge[j]) continue;  // chords of one arc (sweep < 2 pi) never cross
      }
      const auto [p, q] = piece(a, pa.piece);
      const auto [r, t] = piece(same ? a : b, pb.piece);
      if (segments_touch(p, q, r, t)) return Crossing{pa.piece, pb.piece, touch_point(p, q, r, t)};
    }
    active.push_back(&box);
  }
  return std::nullopt;
}

}  // namespace sphswe::geometry::detail

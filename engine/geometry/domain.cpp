#include "sphswe/geometry/domain.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <unordered_map>

#include "sampled_outline.hpp"
#include "sphswe/core/error.hpp"

namespace sphswe::geometry {

using detail::point_text;

namespace {

Point left(Point t) noexcept { return {-t[1], t[0]}; }
Point scaled(Point a, real s) noexcept { return {a[0] * s, a[1] * s}; }
real distance(Point a, Point b) noexcept { return std::hypot(a[0] - b[0], a[1] - b[1]); }

std::string island_name(std::size_t k) { return "island " + std::to_string(k); }

// "vertex 3 (x, y)" or "a point of edge 2 (x, y)" for sample j of a sampled outline.
std::string sample_name(const Outline& o, const detail::Polyline& line, std::size_t j) {
  const std::size_t e = line.edge[j];
  const Point p = line.points[j];
  if (p == o.edges()[e].a) return "vertex " + std::to_string(e) + " " + point_text(p);
  return "a point of edge " + std::to_string(e) + " " + point_text(p);
}

}  // namespace

struct Domain::EdgeIndex {
  struct Entry {
    std::uint32_t wall, edge;
    bool operator<(const Entry& o) const noexcept { return wall < o.wall || (wall == o.wall && edge < o.edge); }
    bool operator==(const Entry& o) const noexcept = default;
  };
  Point origin{};
  real h = 1;
  long nx = 1, ny = 1;
  std::vector<std::size_t> start;  // cell (i, j) = j * nx + i holds entries[start[c], start[c + 1])
  std::vector<Entry> entries;

  // Monotone in the coordinate, so an edge's box and the points on it land in consistent cells.
  long cell(real coordinate, int axis) const noexcept {
    const real u = std::floor((coordinate - origin[axis]) / h);
    const long n = axis == 0 ? nx : ny;
    return u >= real(n - 1) ? n - 1 : u >= 0 ? long(u) : 0;  // NaN lands in cell 0, not in UB
  }
  template <class F>
  void for_cell(long i, long j, F&& f) const {
    const std::size_t c = std::size_t(j * nx + i);
    for (std::size_t k = start[c]; k < start[c + 1]; ++k) f(entries[k]);
  }
};

struct Domain::SideRaster {
  enum Side : std::uint8_t { outside = 0, inside = 1, near_wall = 2 };
  Point origin{};
  real h = 1;
  long nx = 1, ny = 1;
  std::vector<std::uint8_t> side;  // while building: cell (i, j) = j * nx + i, a byte each

  // Looked up: 2 bits a cell, in tiles of 16 x 16 cells, one 64-byte cache line each. The byte
  // rows (1 MB) missed the cache on nearly every query of a step's pass over the particles
  // (88 % of contains() waited on that load, 4.3 % of a coupled junction's profile); a
  // neighbourhood of particles now shares a few lines of 256 kB (bench_geometry,
  // BM_domain_contains_in_step: 21 -> 8 ns a query).
  static constexpr long tile = 16;
  long tiles_x = 1;
  real inv_h = 1;
  std::vector<std::uint64_t> packed;  // tile (ti, tj) = words [8 (tj tiles_x + ti), +8)

  // A point's cell (i, j), or false off the raster. A point that rounding puts in the
  // neighbouring cell is still answered right: near_wall reaches a hair beyond each cell (see
  // the constructor).
  bool cell(Point p, long& i, long& j) const noexcept {
    const real u = (p[0] - origin[0]) * inv_h, w = (p[1] - origin[1]) * inv_h;  // an ulp off p / h: covered
    if (!(u >= 0 && w >= 0 && u < real(nx) && w < real(ny))) return false;  // NaN too
    i = long(u);
    j = long(w);
    return true;
  }
  // Cell (i, j)'s word in `packed` and its bit offset there.
  std::size_t word_of(long i, long j, unsigned& shift) const noexcept {
    const auto ui = std::size_t(i), uj = std::size_t(j), t = std::size_t(tile);
    const std::size_t within = (uj % t) * t + ui % t;  // 0 .. 255: 32 cells a word
    shift = unsigned(2 * (within % 32));
    return ((uj / t) * std::size_t(tiles_x) + ui / t) * 8 + within / 32;
  }
  std::uint8_t side_at(long i, long j) const noexcept {
    unsigned shift = 0;
    const std::size_t word = word_of(i, j, shift);
    return std::uint8_t((packed[word] >> shift) & 3u);
  }
  void pack() {
    inv_h = 1 / h;
    tiles_x = (nx + tile - 1) / tile;
    const long tiles_y = (ny + tile - 1) / tile;
    packed.assign(std::size_t(tiles_x * tiles_y * 8), 0);  // outside = 0 pads the last tiles
    // A row of tiles owns its words: rows in parallel.
    tbb::parallel_for(tbb::blocked_range<long>(0, tiles_y), [&](const tbb::blocked_range<long>& rows) {
      for (long j = rows.begin() * tile; j < std::min(ny, rows.end() * tile); ++j)
        for (long i = 0; i < nx; ++i) {
          unsigned shift = 0;
          const std::size_t word = word_of(i, j, shift);
          packed[word] |= std::uint64_t(side[std::size_t(j * nx + i)]) << shift;
        }
    });
    side.clear();
    side.shrink_to_fit();
  }
};

Domain::Domain(Outline outer, std::vector<Outline> islands) : outer_(std::move(outer)), islands_(std::move(islands)) {
  const detail::Polyline outer_line = detail::sample(outer_.edges());
  std::vector<detail::Polyline> lines;
  for (const Outline& island : islands_) lines.push_back(detail::sample(island.edges()));

  for (std::size_t k = 0; k < islands_.size(); ++k) {
    const detail::Polyline& line = lines[k];
    for (std::size_t j = 0; j < line.points.size(); ++j)
      if (!outer_.contains(line.points[j]))
        throw InputError("domain: " + island_name(k) + " is not inside the outer outline: its " +
                         sample_name(islands_[k], line, j) + " is outside");
    if (const auto hit = detail::first_crossing(line, outer_line, false))
      throw InputError("domain: " + island_name(k) + " crosses the outer outline: its edge " +
                       std::to_string(line.edge[hit->piece_a]) + " meets outer edge " +
                       std::to_string(outer_line.edge[hit->piece_b]) + " near " + point_text(hit->where));
  }
  for (std::size_t k = 0; k < islands_.size(); ++k)
    for (std::size_t l = k + 1; l < islands_.size(); ++l) {
      const auto inside = [&](std::size_t in, std::size_t of) {
        for (std::size_t j = 0; j < lines[in].points.size(); ++j)
          if (islands_[of].contains(lines[in].points[j]))
            throw InputError("domain: islands " + std::to_string(k) + " and " + std::to_string(l) + " overlap: the " +
                             sample_name(islands_[in], lines[in], j) + " of " + island_name(in) + " is inside " +
                             island_name(of));
      };
      inside(l, k);
      inside(k, l);
      if (const auto hit = detail::first_crossing(lines[k], lines[l], false))
        throw InputError("domain: islands " + std::to_string(k) + " and " + std::to_string(l) + " overlap: edge " +
                         std::to_string(lines[k].edge[hit->piece_a]) + " of " + island_name(k) + " meets edge " +
                         std::to_string(lines[l].edge[hit->piece_b]) + " of " + island_name(l) + " near " +
                         point_text(hit->where));
    }

  // About one cell per edge (at most 4096 a side) over the outer box, which holds every wall.
  auto index = std::make_shared<EdgeIndex>();
  const auto box = outer_.bounding_box();
  std::size_t total = outer_.edges().size();
  for (const Outline& island : islands_) total += island.edges().size();
  const real width = box[1][0] - box[0][0], height = box[1][1] - box[0][1];
  index->h = std::max(std::sqrt(width * height / real(total)), std::max(width, height) / 4096);
  index->origin = box[0];
  index->nx = std::max(1L, long(std::ceil(width / index->h)));
  index->ny = std::max(1L, long(std::ceil(height / index->h)));
  const real pad = 1e-9 * index->h;
  std::vector<std::size_t> count(std::size_t(index->nx * index->ny) + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::size_t> fill;
    if (pass == 1) {
      index->start.assign(count.size(), 0);
      for (std::size_t c = 0; c + 1 < count.size(); ++c) index->start[c + 1] = index->start[c] + count[c];
      index->entries.resize(index->start.back());
      fill.assign(index->start.begin(), index->start.end() - 1);
    }
    for (std::size_t w = 0; w <= islands_.size(); ++w) {
      const auto& edges = (w == 0 ? outer_ : islands_[w - 1]).edges();
      for (std::size_t k = 0; k < edges.size(); ++k) {
        const auto b = detail::edge_box(edges[k]);
        const long i0 = index->cell(b[0][0] - pad, 0), i1 = index->cell(b[1][0] + pad, 0);
        const long j0 = index->cell(b[0][1] - pad, 1), j1 = index->cell(b[1][1] + pad, 1);
        for (long j = j0; j <= j1; ++j)
          for (long i = i0; i <= i1; ++i) {
            const std::size_t c = std::size_t(j * index->nx + i);
            if (pass == 0) ++count[c];
            else index->entries[fill[c]++] = {std::uint32_t(w), std::uint32_t(k)};
          }
      }
    }
  }
  index_ = std::move(index);

  // The side raster: about 2^20 square cells over the outer box. A cell no wall comes within
  // its half-diagonal of (plus a hair for rounding) holds no wall, so each of its points is on
  // the same side as any other; a run of such cells along a row is one connected wall-free
  // set, so one crossing test answers for the whole run.
  auto raster = std::make_shared<SideRaster>();
  constexpr real cells = real(1 << 20);
  raster->h = std::max(std::sqrt(width * height / cells), std::max(width, height) / 8192);  // > 0: outlines have area
  raster->origin = box[0];
  // floor + 1: the raster covers the box's far sides with room to spare, whatever the rounding.
  raster->nx = long(std::floor(width / raster->h)) + 1;
  raster->ny = long(std::floor(height / raster->h)) + 1;
  raster->side.assign(std::size_t(raster->nx * raster->ny), SideRaster::outside);
  const real reach = raster->h * (real(0.5) * std::numbers::sqrt2 * (1 + 1e-6) + 1e-6);
  struct EdgeBand {  // an edge and its bounding box widened by `reach`
    const Edge* edge;
    std::array<Point, 2> box;
  };
  std::vector<EdgeBand> bands;
  for (std::size_t w = 0; w <= islands_.size(); ++w)
    for (const Edge& e : (w == 0 ? outer_ : islands_[w - 1]).edges()) {
      auto b = detail::edge_box(e);
      b[0] = {b[0][0] - reach, b[0][1] - reach};
      b[1] = {b[1][0] + reach, b[1][1] + reach};
      bands.push_back({&e, b});
    }
  const SideRaster& r = *raster;
  tbb::parallel_for(tbb::blocked_range<long>(0, r.ny), [&](const tbb::blocked_range<long>& rows) {
    for (long j = rows.begin(); j != rows.end(); ++j) {
      std::uint8_t* row = raster->side.data() + j * r.nx;
      const real y = r.origin[1] + (real(j) + real(0.5)) * r.h;
      // Cells whose centres lie in [lo, hi] get the exact distance test.
      const auto test = [&](const Edge& e, real lo, real hi) {
        const long i0 = std::max(0L, long(std::floor((lo - r.origin[0]) / r.h - real(0.5))));
        const long i1 = std::min(r.nx - 1, long(std::ceil((hi - r.origin[0]) / r.h - real(0.5))));
        for (long i = i0; i <= i1; ++i) {
          if (row[i] == SideRaster::near_wall) continue;
          const Point centre{r.origin[0] + (real(i) + real(0.5)) * r.h, y};
          if (detail::closest_on_edge(e, centre).distance <= reach) row[i] = SideRaster::near_wall;
        }
      };
      for (const EdgeBand& c : bands) {
        if (y < c.box[0][1] || y > c.box[1][1]) continue;
        const Edge& e = *c.edge;
        if (e.arc) {
          // Within reach of the arc means within reach of its circle: the ring's chords on this
          // row (widened by twice the 1e-6 R an arc's end may sit off its circle).
          const real dy = y - e.centre[1], slack = reach + 2e-6 * e.radius;
          const real outer = e.radius + slack, inner = std::max(real(0), e.radius - slack);
          const real far = std::sqrt(std::max(real(0), outer * outer - dy * dy));
          const real near = std::abs(dy) < inner ? std::sqrt(inner * inner - dy * dy) : real(0);
          test(e, std::max(c.box[0][0], e.centre[0] - far), std::min(c.box[1][0], e.centre[0] - near));
          test(e, std::max(c.box[0][0], e.centre[0] + near), std::min(c.box[1][0], e.centre[0] + far));
        } else if (e.a[1] != e.b[1]) {
          // The segment's part within reach of the row in y, widened by reach in x.
          const real t0 = std::clamp((y - reach - e.a[1]) / (e.b[1] - e.a[1]), real(0), real(1));
          const real t1 = std::clamp((y + reach - e.a[1]) / (e.b[1] - e.a[1]), real(0), real(1));
          const real x0 = e.a[0] + t0 * (e.b[0] - e.a[0]), x1 = e.a[0] + t1 * (e.b[0] - e.a[0]);
          test(e, std::min(x0, x1) - reach, std::max(x0, x1) + reach);
        } else {
          test(e, c.box[0][0], c.box[1][0]);
        }
      }
      for (long i = 0; i < r.nx;) {
        if (row[i] == SideRaster::near_wall) {
          ++i;
          continue;
        }
        const Point centre{r.origin[0] + (real(i) + real(0.5)) * r.h, y};
        const auto side = contains_by_crossing(centre) ? SideRaster::inside : SideRaster::outside;
        for (; i < r.nx && row[i] != SideRaster::near_wall; ++i) row[i] = side;
      }
    }
  });
  raster->pack();
  raster_ = std::move(raster);
}

bool Domain::contains(Point p) const noexcept {
  long i = 0, j = 0;
  if (!raster_->cell(p, i, j)) return false;  // off the outer box: outside the outer outline
  const std::uint8_t side = raster_->side_at(i, j);
  return side == SideRaster::near_wall ? contains_by_crossing(p) : side == SideRaster::inside;
}

bool Domain::contains_by_crossing(Point p) const noexcept {
  // Crossing numbers along the ray towards +x, as Outline::contains, but only over the edges
  // listed in the cells of p's row from p's cell eastwards (every crossing of the ray is there).
  const EdgeIndex& ix = *index_;
  const auto box = outer_.bounding_box();
  if (!(p[1] >= box[0][1] && p[1] <= box[1][1] && p[0] <= box[1][0])) return false;
  thread_local std::vector<EdgeIndex::Entry> found;
  found.clear();
  const long j = ix.cell(p[1], 1);
  for (long i = ix.cell(p[0], 0); i < ix.nx; ++i) ix.for_cell(i, j, [&](const EdgeIndex::Entry& e) { found.push_back(e); });
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
  bool in_outer = false;
  for (std::size_t k = 0; k < found.size();) {
    const std::uint32_t wall = found[k].wall;
    const auto& edges = (wall == 0 ? outer_ : islands_[wall - 1]).edges();
    bool inside = false;
    for (; k < found.size() && found[k].wall == wall; ++k)
      detail::for_each_crossing(edges[found[k].edge], p[1], [&](real x) {
        if (p[0] < x) inside = !inside;
      });
    if (wall == 0) in_outer = inside;
    else if (inside) return false;
  }
  return in_outer;
}

Domain::WallHit Domain::nearest_wall(Point p) const noexcept {
  // Rings of cells around p's cell until no unvisited cell can hold anything nearer. Ties:
  // lower wall, then lower edge, as when comparing the outlines' own nearest() answers in order.
  const EdgeIndex& ix = *index_;
  const long cx = ix.cell(p[0], 0), cy = ix.cell(p[1], 1);
  detail::EdgeClosest best{p, 0, -1, std::numeric_limits<real>::infinity()};
  EdgeIndex::Entry best_entry{0, 0};
  const auto visit = [&](const EdgeIndex::Entry& e) {
    const auto& edges = (e.wall == 0 ? outer_ : islands_[e.wall - 1]).edges();
    const detail::EdgeClosest c = detail::closest_on_edge(edges[e.edge], p);
    if (c.distance < best.distance || (c.distance == best.distance && e < best_entry)) best = c, best_entry = e;
  };
  for (long r = 0;; ++r) {
    const long i0 = cx - r, i1 = cx + r, j0 = cy - r, j1 = cy + r;
    for (long j = std::max(j0, 0L); j <= std::min(j1, ix.ny - 1); ++j) {
      if (j == j0 || j == j1) {
        for (long i = std::max(i0, 0L); i <= std::min(i1, ix.nx - 1); ++i) ix.for_cell(i, j, visit);
      } else {
        if (i0 >= 0) ix.for_cell(i0, j, visit);
        if (i1 < ix.nx && i1 != i0) ix.for_cell(i1, j, visit);
      }
    }
    if (i0 <= 0 && j0 <= 0 && i1 >= ix.nx - 1 && j1 >= ix.ny - 1) break;
    // Distance from p to the nearest side of the visited block that has cells beyond it.
    real bound = std::numeric_limits<real>::infinity();
    if (i0 > 0) bound = std::min(bound, p[0] - (ix.origin[0] + real(i0) * ix.h));
    if (i1 < ix.nx - 1) bound = std::min(bound, ix.origin[0] + real(i1 + 1) * ix.h - p[0]);
    if (j0 > 0) bound = std::min(bound, p[1] - (ix.origin[1] + real(j0) * ix.h));
    if (j1 < ix.ny - 1) bound = std::min(bound, ix.origin[1] + real(j1 + 1) * ix.h - p[1]);
    if (best.distance < bound - 1e-9 * ix.h) break;
  }
  const Outline& wall = best_entry.wall == 0 ? outer_ : islands_[best_entry.wall - 1];
  const Outline::Nearest n = detail::finish_nearest(wall, p, best_entry.edge, best);
  return {n.point, best_entry.wall == 0 ? n.normal : scaled(n.normal, -1), n.distance, best_entry.wall, n.edge};
}

bool Domain::wall_closer_than(Point p, real distance) const noexcept {
  const EdgeIndex& ix = *index_;
  const long i0 = ix.cell(p[0] - distance, 0), i1 = ix.cell(p[0] + distance, 0);
  const long j0 = ix.cell(p[1] - distance, 1), j1 = ix.cell(p[1] + distance, 1);
  bool closer = false;
  for (long j = j0; j <= j1 && !closer; ++j)
    for (long i = i0; i <= i1 && !closer; ++i)
      ix.for_cell(i, j, [&](const EdgeIndex::Entry& e) {
        const auto& edges = (e.wall == 0 ? outer_ : islands_[e.wall - 1]).edges();
        if (!closer && detail::closest_on_edge(edges[e.edge], p).distance < distance) closer = true;
      });
  return closer;
}

std::array<Point, 2> Domain::lattice_box(const Outline* fill) const {
  std::array<Point, 2> box = bounding_box();
  if (fill) {
    const auto f = fill->bounding_box();
    for (int d = 0; d < 2; ++d) box[0][d] = std::max(box[0][d], f[0][d]), box[1][d] = std::min(box[1][d], f[1][d]);
  }
  return box;
}

std::vector<Point> Domain::lattice_points(real dx, Point origin, const Outline* fill, real clearance) const {
  if (!(std::isfinite(dx) && dx > 0)) throw InputError("lattice: spacing dx must be a finite number > 0, got " + number_text(dx));
  if (!(std::isfinite(clearance) && clearance >= 0))
    throw InputError("lattice: clearance must be a finite number >= 0, got " + number_text(clearance));
  return lattice_points({dx, dx}, origin, fill, real(0.5) * dx * clearance);
}

std::vector<Point> Domain::lattice_points(std::array<real, 2> spacing, Point origin, const Outline* fill, real min_distance) const {
  for (int d = 0; d < 2; ++d)
    if (!(std::isfinite(spacing[d]) && spacing[d] > 0))
      throw InputError(std::string("lattice: spacing ") + (d == 0 ? "dx" : "dy") + " must be a finite number > 0, got " +
                       number_text(spacing[d]));
  if (!(std::isfinite(min_distance) && min_distance >= 0))
    throw InputError("lattice: clearance must be a finite distance >= 0, got " + number_text(min_distance));
  if (!std::isfinite(origin[0]) || !std::isfinite(origin[1]))
    throw InputError("lattice: origin " + point_text(origin) + " is not finite");

  const std::array<Point, 2> box = lattice_box(fill);
  std::array<real, 2> first{}, last{};
  for (int d = 0; d < 2; ++d) {
    first[d] = std::ceil((box[0][d] - origin[d]) / spacing[d] - real(0.5));
    last[d] = std::floor((box[1][d] - origin[d]) / spacing[d] - real(0.5));
  }
  if (last[0] < first[0] || last[1] < first[1]) return {};
  const real nodes = (last[0] - first[0] + 1) * (last[1] - first[1] + 1);
  if (nodes > 4e9)
    throw InputError("lattice: spacing " + number_text(spacing[0]) + " x " + number_text(spacing[1]) + " gives " +
                     number_text(nodes) + " lattice nodes over the domain's bounding box (limit 4e9)");

  const real forgiven = min_distance - 1e-9 * std::min(spacing[0], spacing[1]);
  const auto rows = std::size_t(last[1] - first[1] + 1), cols = std::size_t(last[0] - first[0] + 1);
  std::vector<std::vector<Point>> per_row(rows);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t j = range.begin(); j != range.end(); ++j) {
      const real y = origin[1] + (first[1] + real(j) + real(0.5)) * spacing[1];
      for (std::size_t i = 0; i < cols; ++i) {
        const Point p{origin[0] + (first[0] + real(i) + real(0.5)) * spacing[0], y};
        if (fill && !fill->contains(p)) continue;
        if (!contains(p)) continue;
        if (wall_closer_than(p, forgiven)) continue;
        per_row[j].push_back(p);
      }
    }
  });
  std::vector<Point> points;
  for (const auto& row : per_row) points.insert(points.end(), row.begin(), row.end());
  return points;
}

std::vector<Domain::WallParticle> Domain::wall_particles(real dx, int layers) const {
  if (!(std::isfinite(dx) && dx > 0))
    throw InputError("wall particles: spacing dx must be a finite number > 0, got " + number_text(dx));
  if (layers < 0) throw InputError("wall particles: layers must be >= 0, got " + std::to_string(layers));

  struct Candidate {
    Point position;
    std::size_t layer;
  };
  std::vector<Candidate> candidates;
  for (std::size_t w = 0; w <= islands_.size(); ++w) {
    const Outline& wall = w == 0 ? outer_ : islands_[w - 1];
    // Water normal = side * left normal of the edge direction (outer: inward; island: outward).
    const real side = (wall.signed_area() > 0 ? 1 : -1) * (w == 0 ? 1 : -1);
    const auto& edges = wall.edges();
    for (std::size_t k = 0; k < edges.size(); ++k) {
      const Edge& e = edges[k];
      for (int layer = 0; layer < layers; ++layer) {
        const real offset = (layer + real(0.5)) * dx;
        if (!e.arc) {
          const Point beyond = scaled(left(e.tangent(0)), -side * offset);
          const auto parts = std::max<long>(1, std::lround(e.length() / dx));
          for (long i = 0; i < parts; ++i) {
            const Point q = e.at((i + real(0.5)) / real(parts));
            candidates.push_back({{q[0] + beyond[0], q[1] + beyond[1]}, std::size_t(layer)});
          }
          continue;
        }
        // Left of a counter-clockwise arc is its centre, so "beyond" is outward when side * sweep > 0.
        const real radius = e.radius + (side * e.sweep > 0 ? offset : -offset);
        if (!(radius > 0)) continue;
        const auto parts = std::max<long>(1, std::lround(std::abs(e.sweep) * radius / dx));
        for (long i = 0; i < parts; ++i) {
          const real angle = e.start_angle + e.sweep * (i + real(0.5)) / real(parts);
          candidates.push_back(
              {{e.centre[0] + radius * std::cos(angle), e.centre[1] + radius * std::sin(angle)}, std::size_t(layer)});
        }
      }
      // The corner at the end vertex: the turn from this edge to the next, positive to the left.
      // It opens a gap between the offset curves when it turns towards the water side. Each
      // edge's layers run on past the vertex, one spacing apart, up to the gap's bisector: the
      // lattice both edges' rows lie on (at a right angle, the square block). Filled by arcs
      // around the vertex instead, a right angle's first layer had one particle 0.5 dx from the
      // vertex where the lattice has one at 0.71 dx: its pressure kicked the corner's water
      // diagonally (0.1 m/s in 0.25 s in a basin at rest with the conservative pressure; a
      // standing wave there came out with more than its amplitude in noise).
      const Edge& next = edges[(k + 1) % edges.size()];
      const Point t1 = e.tangent(1), t2 = next.tangent(0);
      const real turn = std::atan2(t1[0] * t2[1] - t1[1] * t2[0], t1[0] * t2[0] + t1[1] * t2[1]);
      if (!(side * turn > 1e-12)) continue;
      const Point n1 = scaled(left(t1), -side), n2 = scaled(left(t2), -side);  // out of the water beyond each edge
      // Up to the bisector, and no farther from the vertex than the layers reach beyond an edge:
      // a particle farther from every wall is beyond the support of all water (a sharp corner's
      // mitre is cut there).
      const real reach = (layers + real(0.5)) * dx;
      for (int layer = 0; layer < layers; ++layer) {
        const real offset = (layer + real(0.5)) * dx;
        for (int from_next = 0; from_next < 2; ++from_next) {
          const Point along = from_next ? scaled(t2, -1) : t1, out = from_next ? n2 : n1, other = from_next ? n1 : n2;
          for (long i = 0;; ++i) {
            const real s = (i + real(0.5)) * dx;
            const Point r{s * along[0] + offset * out[0], s * along[1] + offset * out[1]};
            if (std::hypot(r[0], r[1]) > reach) break;
            // This edge's side of the bisector (ties to the first edge): nearer its normal's direction.
            const real own = r[0] * out[0] + r[1] * out[1], theirs = r[0] * other[0] + r[1] * other[1];
            if (from_next ? !(own > theirs) : own < theirs) break;
            candidates.push_back({{e.b[0] + r[0], e.b[1] + r[1]}, std::size_t(layer)});
          }
        }
      }
    }
  }

  std::vector<char> wet(candidates.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) wet[i] = contains(candidates[i].position);
  });

  // First come, first kept: a hash grid of cell 0.5 dx finds kept particles closer than 0.5 dx.
  const real cell = real(0.5) * dx;
  const auto key = [](std::int64_t ix, std::int64_t iy) {
    return (std::uint64_t(ix) << 32) ^ (std::uint64_t(iy) & 0xffffffffu);
  };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (wet[i]) continue;
    const Point p = candidates[i].position;
    const auto ix = std::int64_t(std::floor(p[0] / cell)), iy = std::int64_t(std::floor(p[1] / cell));
    bool crowded = false;
    for (std::int64_t a = ix - 1; a <= ix + 1 && !crowded; ++a)
      for (std::int64_t b = iy - 1; b <= iy + 1 && !crowded; ++b) {
        const auto it = grid.find(key(a, b));
        if (it == grid.end()) continue;
        for (std::size_t j : it->second)
          if (distance(candidates[j].position, p) < cell) {
            crowded = true;
            break;
          }
      }
    if (crowded) continue;
    grid[key(ix, iy)].push_back(i);
    kept.push_back(i);
  }

  std::vector<WallParticle> particles(kept.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kept.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Candidate& c = candidates[kept[i]];
      const WallHit hit = nearest_wall(c.position);
      particles[i] = {c.position, hit.point, hit.normal, hit.distance, hit.wall, c.layer, false};
      int behind = 0;
      for (std::size_t w = 0; w <= islands_.size() && behind < 2; ++w)
        for (const Edge& e : (w == 0 ? outer_ : islands_[w - 1]).edges()) {
          const detail::EdgeClosest closest = detail::closest_on_edge(e, c.position);
          if (closest.end == -1 && closest.distance < layers * dx && ++behind == 2) break;
        }
      particles[i].shared = behind >= 2;
    }
  });
  return particles;
}

std::vector<Domain::MirrorImage> Domain::mirror_images(Point p, real range, const std::vector<bool>& walls) const {
  std::vector<MirrorImage> images;
  for (std::size_t w = 0; w <= islands_.size(); ++w) {
    if (w >= walls.size() || !walls[w]) continue;
    const Outline& wall = w == 0 ? outer_ : islands_[w - 1];
    // Water normal = side * left normal of the edge direction (as in wall_particles).
    const real side = (wall.signed_area() > 0 ? 1 : -1) * (w == 0 ? 1 : -1);
    const auto& edges = wall.edges();
    for (std::size_t k = 0; k < edges.size(); ++k) {
      const Edge& e = edges[k];
      const detail::EdgeClosest c = detail::closest_on_edge(e, p);
      if (c.end == -1 && c.distance < range && c.distance > 0) {
        if (!e.arc) {
          const Point n = scaled(left(e.tangent(0)), side);
          const real along = (p[0] - e.a[0]) * n[0] + (p[1] - e.a[1]) * n[1];
          if (along > 0) images.push_back({{p[0] - 2 * along * n[0], p[1] - 2 * along * n[1]}, n, false, w});
        } else {
          const real rho = distance(p, e.centre);
          const real image_radius = 2 * e.radius - rho;
          if (rho > 0 && image_radius > 0) {
            const Point radial{(p[0] - e.centre[0]) / rho, (p[1] - e.centre[1]) / rho};
            // Into the water: towards the centre if the water is inside the circle.
            const Point n = rho < e.radius ? Point{-radial[0], -radial[1]} : radial;
            images.push_back({{e.centre[0] + image_radius * radial[0], e.centre[1] + image_radius * radial[1]}, n,
                              false, w});
          }
        }
      }
      // The corner at the end vertex, convex as seen from the water when the wall turns
      // towards the water side there.
      const Edge& next = edges[(k + 1) % edges.size()];
      const Point t1 = e.tangent(1), t2 = next.tangent(0);
      const real turn = t1[0] * t2[1] - t1[1] * t2[0];
      const real to_vertex = distance(p, e.b);
      if (side * turn > 1e-12 && to_vertex < range && to_vertex > 0)
        images.push_back({{2 * e.b[0] - p[0], 2 * e.b[1] - p[1]},
                          {(p[0] - e.b[0]) / to_vertex, (p[1] - e.b[1]) / to_vertex},
                          true,
                          w});
    }
  }
  std::erase_if(images, [&](const MirrorImage& image) { return contains(image.position); });
  return images;
}

}  // namespace sphswe::geometry

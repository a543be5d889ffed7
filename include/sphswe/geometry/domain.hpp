#pragma once
// The 2D computational region: an outer outline with islands cut out of it. Provides what a
// particle solver needs from its walls: containment, the nearest wall with the normal pointing
// into the water, initial fluid lattices and layers of wall (boundary) particles.
#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "sphswe/geometry/outline.hpp"

namespace sphswe::geometry {

/// A 2D region: the water may be where it is inside `outer` and outside every island.
class Domain {
 public:
  /// InputError if an island is not inside outer or islands overlap (checked on the outlines
  /// sampled every 2 degrees along arcs: sample containment plus crossing of the sampled curves).
  Domain(Outline outer, std::vector<Outline> islands = {});

  /// Same answer as outer().contains(p) && no islands()[k].contains(p). A fine raster over the
  /// outer box answers for every cell no wall comes near (a table lookup, 2 bits a cell in tiles
  /// of one cache line); points in the cells a wall passes near take the crossing test over a
  /// uniform grid of the walls' edges.
  bool contains(Point p) const noexcept;
  const Outline& outer() const noexcept { return outer_; }
  const std::vector<Outline>& islands() const noexcept { return islands_; }

  struct WallHit {
    Point point;
    Point normal;
    real distance;
    std::size_t wall;
    std::size_t edge;
  };
  /// Nearest wall point over the outer outline (wall 0) and the islands (wall 1 + k); `normal` points
  /// INTO THE WATER side (for the outer outline: inward; for an island: outward from the island).
  /// Ties go to the lower wall index, then the lower edge: the same answer as taking the nearest
  /// of outer().nearest(p) and islands()[k].nearest(p), found through the edge grid.
  WallHit nearest_wall(Point p) const noexcept;
  std::array<Point, 2> bounding_box() const noexcept { return outer_.bounding_box(); }
  /// The box a lattice over `fill` (the whole domain if null) covers: the domain's bounding box
  /// within fill's.
  std::array<Point, 2> lattice_box(const Outline* fill) const;

  /// Points of a square lattice with spacing dx (nodes at origin + (i + 1/2, j + 1/2) dx) that are
  /// inside the domain, at least 0.5*dx*clearance from every wall, and inside `fill` if given
  /// (fill: an Outline, e.g. the polygon an initial condition fills). Deterministic order
  /// (row-major by j then i). The clearance test forgives 1e-9 dx of rounding, so a wall exactly
  /// half a spacing from a row of nodes keeps that row. InputError if dx is not finite and > 0
  /// or clearance < 0.
  std::vector<Point> lattice_points(real dx, Point origin, const Outline* fill = nullptr, real clearance = 1.0) const;
  /// The same for a rectangular lattice of spacings (sx, sy) (nodes at origin + ((i + 1/2) sx,
  /// (j + 1/2) sy)) and nodes at least `min_distance` from every wall (rounding forgiven as
  /// above). InputError if a spacing is not finite and > 0 or min_distance < 0.
  std::vector<Point> lattice_points(std::array<real, 2> spacing, Point origin, const Outline* fill, real min_distance) const;

  /// Wall (boundary) particles lining every wall OUTSIDE the water, for dummy (Adami et al. 2012)
  /// or repellent particles: `layers` offset curves at distances (k + 1/2) dx, k = 0..layers-1, beyond
  /// each wall, with particles spaced ~dx along each curve (each edge's offset curve is divided into
  /// round(length/dx) equal parts, >= 1, one particle at the middle of each part; arcs offset as
  /// concentric arcs, exactly on the circle; an arc whose offset radius would be <= 0 gets no
  /// particles on that layer).
  /// Corners: where the wall is convex as seen from the water (the offset curves of two edges
  /// leave a gap outside), each edge's layers run on past the vertex at dx apart, up to the
  /// gap's bisector and no farther than (layers + 1/2) dx from the vertex (at a right angle the
  /// square block of the water's lattice; domain.cpp has why not arcs); where
  /// concave (offset curves overlap), drop any particle closer than 0.5*dx to one already
  /// kept, and drop any that lies inside the water (both rules apply to every particle).
  /// Every wall particle records its nearest wall point and the normal there pointing into the
  /// water (from nearest_wall: `wall` is the wall of that point, `distance` the distance to it),
  /// and `layer` the layer k of the curve it was placed on. Order: by wall, edge, layer, then
  /// along the edge, each edge followed by the corner at its end vertex. InputError if dx is not
  /// finite and > 0 or layers < 0.
  struct WallParticle {
    Point position;
    Point wall_point;
    Point normal;
    real distance;
    std::size_t wall;
    std::size_t layer;
    /// Behind two edges at once, each within the layers' depth and with its foot inside that
    /// edge (the corner square of a corner concave as seen from the water, or a wall thinner
    /// than the layers): the particle borders water on two walls of different normals.
    bool shared = false;
  };
  std::vector<WallParticle> wall_particles(real dx, int layers) const;
  /// Mirror (ghost) images of a point of the water within `range` of the walls flagged in
  /// `walls` (indexed as WallHit::wall; missing entries count as false): plane symmetry across
  /// every straight edge whose foot point lies inside the edge (Colagrossi & Landrini 2003), radial
  /// symmetry across arcs (image radius 2R - rho), and point symmetry through every convex corner
  /// (as seen from the water) within range (Ferrari et al. 2009). Images that fall inside the
  /// water (near concave corners) are dropped. `normal` is the mirror line's unit normal into the
  /// water (point images: from the corner towards p).
  struct MirrorImage {
    Point position;
    Point normal;
    bool point_symmetric;
    std::size_t wall;
  };
  std::vector<MirrorImage> mirror_images(Point p, real range, const std::vector<bool>& walls) const;

 private:
  struct EdgeIndex;   // uniform grid of cells listing the edges whose bounding boxes touch them
  struct SideRaster;  // fine grid of cells: inside, outside, or near a wall (ask the edges)
  /// contains() by crossing numbers over the edge index, exact for any point.
  bool contains_by_crossing(Point p) const noexcept;
  /// nearest_wall(p).distance < distance, looking only at the cells within that distance.
  bool wall_closer_than(Point p, real distance) const noexcept;
  Outline outer_;
  std::vector<Outline> islands_;
  std::shared_ptr<const EdgeIndex> index_;
  std::shared_ptr<const SideRaster> raster_;
};

}  // namespace sphswe::geometry

#pragma once
// A particle's power (Laguerre) cell: the part of the plane nearer to it than to its neighbours
// in the power distance |p - r_j|^2 - w_j (Aurenhammer 1987), with w = V / pi, the squared
// radius of a disc of the particle's own plan area V. With equal weights it is the Voronoi
// cell; with unequal ones the boundary between a large and a small particle moves towards the
// small one, so at a contact between particles of 10 : 1 volume (the 2D dam break's two
// families) each still gets about its own area.
//
// The cell is cut from a square of half-side `reach` around the particle, one half-plane at a
// time (Sutherland-Hodgman), in coordinates relative to the particle. It is the true cell once
// no vertex lies farther than reach / 2 from the particle and every neighbour within reach has
// cut it (a neighbour farther than reach has its bisector beyond reach / 2): closed(). A
// particle at an edge of the water keeps a cell that reaches out to the square: not closed.
#include <array>

#include "sphswe/simd/batch.hpp"

namespace sphswe::geometry {

class PowerCell {
 public:
  /// The square of half-side reach (> 0) around the particle.
  explicit PowerCell(real reach) noexcept;

  /// Cut by neighbour j at offset (dx, dy) = r_j - r_i with weights w_i, w_j: keeps the points
  /// p with |p|^2 - w_i <= |p - (dx, dy)|^2 - w_j. A neighbour whose boundary lies beyond every
  /// vertex changes nothing and costs a comparison.
  void cut_by_neighbour(real dx, real dy, real w_i, real w_j) noexcept {
    // |p|^2 - w_i <= |p - d|^2 - w_j  <=>  p . d <= (|d|^2 + w_i - w_j) / 2: a line at distance
    // (|d|^2 + w_i - w_j) / (2 |d|) from the particle, which cuts nothing beyond every vertex.
    const real r2 = dx * dx + dy * dy;
    if (r2 <= 0) return;
    const real twice_b = r2 + w_i - w_j;
    if (twice_b > 0 && twice_b * twice_b >= 4 * r2 * farthest2_) return;
    clip(dx, dy, 0.5 * twice_b);
  }
  /// Cut by a wall through `offset` (the wall point minus the particle) whose unit normal
  /// (nx, ny) points into the water: keeps the water side.
  void cut_by_wall(real offset_x, real offset_y, real nx, real ny) noexcept;

  bool empty() const noexcept { return count_ < 3; }
  bool closed() const noexcept { return !empty() && farthest2_ <= 0.25 * reach_ * reach_; }
  real area() const noexcept;

 private:
  /// Keeps the points p with p . (ax, ay) <= b.
  void clip(real ax, real ay, real b) noexcept;

  static constexpr int capacity = 64;  ///< vertices: 4 plus at most one per cut, far more than a cell has
  // Two vertex buffers: each cut reads one and writes the other.
  std::array<std::array<real, capacity>, 2> x_, y_;  // not zeroed: only the first count_ are read
  int current_ = 0;
  int count_ = 4;
  real reach_;
  real farthest2_;  ///< the largest |vertex|^2
};

}  // namespace sphswe::geometry

#include "sphswe/swe2d/region_model.hpp"
#include "sphswe/core/planar_length.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "sphswe/core/error.hpp"
#include "sphswe/couple/momentum_head.hpp"
#include "sphswe/geometry/power_cell.hpp"
#include "sphswe/neighbour/traversal.hpp"
#include "sphswe/sph/lattice_renormalisation.hpp"
#include "sphswe/sph/wendland_kernel.hpp"

namespace sphswe::swe2d {
namespace {

using Kernel = WendlandC2<2>;
constexpr real fluid_kind = 0, wall_kind = 1, mirror_kind = 2, buffer_kind = 3;
// Repellent walls: boundary particles per fluid spacing along the wall, and the force's range
// (2 h_w) in fluid spacings: the initial lattice keeps half a spacing clear of every wall.
constexpr real repellent_per_spacing = 8, repellent_range = 0.5;

// Particle shifting stops where the surface changes by more than this fraction of the depth over
// h (a bore: the 2D dam break's is about 0.4, its rarefaction 0.006). With 0.05 the dam break's
// contact spread 1.26 % in one of ten runs (output times and CFL varied), with 0.15 in none of
// eleven (largest 0.92 %), with 0.3 the centreline drifted from 0.021 to 0.026 m
// (cases/dambreak_channel_2d/README.md, "Particle shifting").
constexpr real shift_steepness = 0.15;

FieldRegistry make_registry() {
  FieldRegistry r;
  auto hot = [&](const char* name, const char* units, const char* what, real pad = 0, bool out = false) {
    return r.add({name, units, what, FieldAccess::hot, pad, out});
  };
  auto cold = [&](const char* name, const char* units, const char* what, real pad = 0, bool out = false) {
    return r.add({name, units, what, FieldAccess::cold, pad, out});
  };
  // Rewritten, for every particle that reads it, after each neighbour update's sort and before
  // any read: not permuted (FieldInfo::carried).
  auto scratch = [&](const char* name, const char* units, const char* what, real pad = 0, bool out = false) {
    return r.add({name, units, what, FieldAccess::cold, pad, out, false});
  };
  hot("x", "m", "position x", 1e30, true);
  hot("y", "m", "position y", 1e30, true);
  hot("h", "m", "smoothing length", 1, true);
  hot("V", "m^2", "plan area m / d (dummy particles: spacing^2)", 0);
  hot("d", "m", "depth", 1, true);
  hot("u", "m/s", "velocity x", 0, true);
  hot("v", "m/s", "velocity y", 0, true);
  hot("level", "m", "water-surface level d + zb", 0, true);
  hot("c", "m/s", "celerity sqrt(g d)");
  hot("P", "m^3/s^2", "g d^2 / 2: hydrostatic thrust over water density");
  hot("phi", "1", "weight of the pressure regulariser (0 at rest and at shores)");
  hot("zb", "m", "bed elevation", 0, true);
  hot("Axx", "1", "pair-mean kernel moment matrix, bounded, xx (the pressure's renormalisation: its pair mean's inverse)", 1);
  hot("Axy", "1", "pair-mean kernel moment matrix, bounded, xy", 0);
  hot("Ayy", "1", "pair-mean kernel moment matrix, bounded, yy", 1);
  hot("gx", "1", "water-surface slope d(level)/dx (renormalised)");
  hot("gy", "1", "water-surface slope d(level)/dy (renormalised)");
  hot("one_sided", "1", "how one-sided the neighbourhood is: 0 inside the water, 1 at an edge");
  hot("shore", "1", "1 at an edge held by a rising bed, 0 inside or at an open front", 0, true);
  hot("kind", "1", "0 fluid, 1 dummy wall particle, 2 mirror ghost, 3 buffer particle of an open boundary", 1, true);
  hot("region", "1", "index of the region (order of [[region]] in the case file)", -1, true);
  hot("nud", "m^3/s", "eddy viscosity times depth, nu_t d (turbulence closure; 0 without)", 0);
  cold("m", "m^3", "water volume carried by the particle (constant; dummy: spacing^2 d)", 0, true);
  scratch("inv_lbar", "1", "inverse scalar gradient renormalisation, pair-mean kernel (fluid; read by repellent walls only, the pair passes take A)", 1);
  scratch("div", "1/s", "velocity divergence (renormalised)");
  scratch("x0", "m", "x at the start of the step");
  scratch("y0", "m", "y at the start of the step");
  scratch("u0", "m/s", "u at the start of the step");
  scratch("v0", "m/s", "v at the start of the step");
  scratch("d0", "m", "depth at the start of the step", 1);
  cold("dudt", "m/s^2", "acceleration x");
  cold("dvdt", "m/s^2", "acceleration y");
  cold("dddt", "m/s", "depth rate");
  cold("manning", "s/m^(1/3)", "Manning n of the particle's region");
  cold("nx", "1", "dummy particles: wall normal x (into the water)");
  cold("ny", "1", "dummy particles: wall normal y (into the water)");
  cold("no_slip", "1", "dummy particles: 1 for a no-slip wall");
  cold("corner", "1", "dummy particles: 1 behind two walls (a corner the water wraps around), held at rest");
  scratch("speed", "m/s", "|U|", 0, true);  // refresh_output_fields, before each frame
  cold("parent", "1", "mirror ghosts: index of the fluid particle imaged");
  cold("image", "1", "mirror ghosts: 0 reflection in a line (edges, arcs' tangents), 1 point symmetry (corners)");
  cold("qx", "m", "mirror ghosts: midpoint of parent and image (on the mirror line, or the corner)");
  cold("qy", "m", "mirror ghosts: see qx");
  cold("wall_a", "m/s^2", "|acceleration| from repellent walls");
  cold("cell", "1", "area of the particle's power cell (geometry/power_cell.hpp) over its own area V, when last found; 0: none closed or depth_consistency off");
  scratch("cell_next", "1", "the same, found by this pass");
  scratch("shift_gx", "1/m", "particle shifting: the kernel sum's gradient grad C = sum_j V_j grad W_ij (own h), x (0: shifting off)");
  scratch("shift_gy", "1/m", "particle shifting: grad C, y");
  scratch("shift_gu", "1/(m s)", "particle shifting: grad C . grad u (renormalised), for the velocity's move with the particle");
  scratch("shift_gv", "1/(m s)", "particle shifting: grad C . grad v");
  scratch("shift_edge", "1", "particle shifting: shore as the last pass left it, read by the neighbours in the next");
  scratch("shift_weight", "1", "particle shifting: how much of the shift the particle takes (0 at an edge, at or within 2 h of a shore, across a bore)");
  cold("fill_error", "1", "sum W V_j / sum W cell_j - 1 over the neighbours with a closed cell, times the rest switch and (1 - one_sided)");
  return r;
}

template <class T>
struct ParticleI {
  T x, y, u, v, d, h, inv_h, c, level, zb, P, phi, gx, gy, one_sided, shore, region;
  T Axx = T(0), Axy = T(0), Ayy = T(0);  ///< rates pass only
  T nud = T(0);                          ///< rates pass, Turbulent only
};

template <class T>
inline auto same_region(const T& ri, const T& rj) {
  return ri == rj;
}

/// Pass 0 (dummy particles): Shepard sums of the fluid's level and velocity.
template <class T>
struct WallSums {
  T w = T(0), level = T(0), u = T(0), v = T(0);
  T reach_w = T(0), reach_level = T(0), reach_u = T(0), reach_v = T(0);  ///< the same with the fluid's own h
};

template <class T, class Mask>
inline void wall_pair(WallSums<T>& acc, const ParticleI<T>& i, const T& xj, const T& yj, const T& Vj, const T& hj,
                      const T& uj, const T& vj, const T& levelj, const T& kindj, const T& regionj, const Mask& lanes) {
  const T rx = i.x - xj, ry = i.y - yj;
  const T r = xsimd::sqrt(rx * rx + ry * ry);
  // Fluid and open-boundary buffer: the water a dummy stands next to.
  const auto use = lanes && (kindj == T(fluid_kind) || kindj == T(buffer_kind)) && same_region(i.region, regionj);
  // The pair-mean h, as the rates pass reads the dummy.
  const T w = select(use, Vj * Kernel::value(r, T(2) / (i.h + hj)), T(0));
  acc.w += w;
  acc.level += w * levelj;
  acc.u += w * uj;
  acc.v += w * vj;
  // The moments pass reads it within the fluid's own 2 h_j: for a dummy beyond every pair mean's
  // support but within that (beside water stretched past the walls' lattice, h_j > h_i), the
  // fluid's own kernel (pass_wall_state). Summed in the same loop: a second loop over the dummies
  // left dry (a quarter to a third of the dam break's) would cost more than the one kernel here
  // (the wall pass 5.1 % of BM_step_2d_channel's samples against 4.4 % without it).
  const T wide = select(use, Vj * Kernel::value(r, T(1) / hj), T(0));
  acc.reach_w += wide;
  acc.reach_level += wide * levelj;
  acc.reach_u += wide * uj;
  acc.reach_v += wide * vj;
}

/// Pass 1 (fluid): renormalisation matrix, velocity-gradient and level-gradient sums, edge
/// measures.
template <class T>
struct MomentSums {
  T mxx = T(0), mxy = T(0), myy = T(0);
  T axx = T(0), axy = T(0), ayy = T(0);  ///< the same with the pair-mean kernel (its trace: the scalar lbar)
  T gux = T(0), guy = T(0), gvx = T(0), gvy = T(0), glx = T(0), gly = T(0);
  T ex = T(0), ey = T(0), shepard = T(0);
  T cx = T(0), cy = T(0);  ///< grad C = sum V_j grad W_ij with the own h (particle shifting)
};

/// Pass 1, with the depth's consistency on: over the neighbours with a closed power cell, the
/// kernel-weighted sums of their plan areas V_j = m_j / d_j and of their cells' areas. The same
/// weights on both, so how well the kernel samples the arrangement (a stretched lattice's sum
/// of W is off by 3-16 %) cancels in their ratio.
template <class T>
struct FillSums {
  T area = T(0), cell = T(0);
};

template <bool Fill, bool Shift, class T, class Mask>
inline void moment_pair(MomentSums<T>& acc, const ParticleI<T>& i, const T& xj, const T& yj, const T& Vj,
                        const T& uj, const T& vj, const T& hj, const T& levelj, const T& regionj, FillSums<T>& fill,
                        const T& cellj, const Mask& lanes) {
  const T rx = i.x - xj, ry = i.y - yj;
  const T r = xsimd::sqrt(rx * rx + ry * ry);
  const T inv_hbar = T(2) / (i.h + hj);
  const auto use = lanes && same_region(i.region, regionj);
  const T VF = select(use, Vj * Kernel::gradient_factor(r, i.inv_h), T(0));
  const T VFbar = select(use, Vj * Kernel::gradient_factor(r, inv_hbar), T(0));
  acc.mxx -= VF * rx * rx;
  acc.mxy -= VF * rx * ry;
  acc.myy -= VF * ry * ry;
  acc.axx -= VFbar * rx * rx;
  acc.axy -= VFbar * rx * ry;
  acc.ayy -= VFbar * ry * ry;
  const T du = uj - i.u, dv = vj - i.v, dl = levelj - i.level;
  acc.gux += VF * rx * du;
  acc.guy += VF * ry * du;
  acc.gvx += VF * rx * dv;
  acc.gvy += VF * ry * dv;
  acc.glx += VF * rx * dl;
  acc.gly += VF * ry * dl;
  acc.ex += VFbar * rx;  // sum V_j grad W_ij: zero inside, points into the water at an edge
  acc.ey += VFbar * ry;
  if constexpr (Shift) {  // the same with the own h: the gradient particle shifting works down
    acc.cx += VF * rx;
    acc.cy += VF * ry;
  }
  const T w = Kernel::value(r, inv_hbar);
  acc.shepard += select(use, Vj * w, T(0));
  if constexpr (Fill) {
    // cellj is the cell's area over the particle's own area when it was found: the cell now, had
    // it only followed the depth since, is cellj V_j (so a cell found a step ago does not lag
    // a breathing flow's volume changes).
    const T wc = select(use && cellj > T(0), w * Vj, T(0));
    fill.area += wc;
    fill.cell += wc * cellj;
  }
}

/// Pass 2 (fluid): level diffusion, pressure (pair-renormalised and raw), viscosity.
template <class T>
struct RateSums {
  T diffusion = T(0), ax = T(0), ay = T(0), visc_x = T(0), visc_y = T(0);
  T turb_x = T(0), turb_y = T(0);  ///< the turbulence closure's stress (Turbulent only)
  T diffusion_linear = T(0);  ///< the part of the diffusion a planar surface explains, not yet taken out
  T shore_zone = T(0);        ///< largest shore weight among the neighbours
};

struct RateConstants {
  real g, alpha, beta;
};

template <bool Turbulent, class T, class Mask>
inline void rate_pair(RateSums<T>& acc, const ParticleI<T>& i, const T& xj, const T& yj, const T& Vj, const T& uj,
                      const T& vj, const T& dj, const T& hj, const T& cj, const T& levelj, const T& zbj,
                      const T& Axxj, const T& Axyj, const T& Ayyj, const T& gxj, const T& gyj, const T& one_sidedj,
                      const T& shorej, const T& regionj, const T& nudj, const RateConstants& k, const Mask& lanes) {
  const T rx = i.x - xj, ry = i.y - yj;
  const T r2 = rx * rx + ry * ry;
  const T r = xsimd::sqrt(r2);
  const T h_ij = T(0.5) * (i.h + hj);
  const T c_ij = T(0.5) * (i.c + cj);
  const T d_ij = T(0.5) * (i.d + dj);
  const auto use = lanes && same_region(i.region, regionj);
  const T F = select(use, Kernel::gradient_factor(r, T(1) / h_ij), T(0));
  const T VF = Vj * F;

  // Level diffusion (Brookshaw's Laplacian), with the delta-SPH correction (Antuono et al.
  // 2010) at edges of the water, where a sloping surface's one-sided Laplacian is not zero.
  // Within a kernel support of a shore it is taken out in full (pass_rates, with the not yet
  // corrected part summed here), as in the 1D model.
  const T edge_weight = xsimd::max(i.one_sided, one_sidedj);
  const T linear = T(0.5) * ((i.gx + gxj) * rx + (i.gy + gyj) * ry);
  const T diffusion_factor = T(2 * k.beta) * h_ij * c_ij * VF;
  // In the hydrostatically reconstructed levels (as the pressure below): water up a dry slope
  // from its neighbour's level can give at most its own depth, so a film is not drained to
  // nothing (on a flat bed, or between wet pairs, the plain level difference).
  const T bed_top = xsimd::max(i.zb, zbj);
  const T level_difference = xsimd::max(levelj, bed_top) - xsimd::max(i.level, bed_top);
  acc.diffusion += diffusion_factor * (-level_difference - edge_weight * linear);
  acc.diffusion_linear += diffusion_factor * (T(1) - edge_weight) * linear;
  acc.shore_zone = xsimd::max(acc.shore_zone, select(use && (r < T(2) * h_ij), shorej, T(0)));

  // Pressure (header): -(V_j / d_i) [2 psi_i P_i + g w_ij (level*_j - level*_i)] L_ij grad W_ij.
  const T ux = i.u - uj, uy = i.v - vj;
  const T approach = ux * rx + uy * ry;
  const auto approaching = approach < T(0);
  // d_ij for approaching pairs, d_i for receding ones, blended over a tiny approach speed so
  // the weight is continuous: round-off in a pair at rest must not flip it.
  const T blend = xsimd::min(xsimd::max(-approach / (T(1e-3) * c_ij * h_ij + T(1e-300)), T(0)), T(1));
  const T level_weight = i.d + blend * (d_ij - i.d);
  // At a shore (weight shore_i) the level term is replaced by -g (grad level)_i (pass_rates).
  // The renormalisation L_ij: the inverse of the pair mean of both particles' bounded moment
  // matrices A (pass_kernel_moments), for both terms: the regulariser's stress is then 2 psi P in
  // every direction whatever the particles' arrangement, the level term the gradient of a planar
  // surface in every direction, and the flat-bed pair force antisymmetric. With isotropic A
  // (regulariser_anisotropy = 0) L_ij is I / lbar_ij.
  const T Mxx = T(0.5) * (i.Axx + Axxj), Mxy = T(0.5) * (i.Axy + Axyj), Myy = T(0.5) * (i.Ayy + Ayyj);
  const T inv_det = T(1) / (Mxx * Myy - Mxy * Mxy);
  const T Lxx = Myy * inv_det, Lxy = -Mxy * inv_det, Lyy = Mxx * inv_det;
  const T level_term = (T(1) - i.shore) * T(k.g) * level_weight * level_difference * VF / i.d;
  const T regulariser = T(2) * i.phi * i.P * VF / i.d;
  acc.ax -= (level_term + regulariser) * (Lxx * rx + Lxy * ry);
  acc.ay -= (level_term + regulariser) * (Lxy * rx + Lyy * ry);

  // Monaghan viscosity for approaching pairs, conservative with m_j = V_j d_j and the mean depth.
  const T mu = h_ij * approach / (r2 + T(0.01) * h_ij * h_ij);
  const T visc = select(approaching, T(k.alpha) * c_ij * mu / d_ij * dj * VF, T(0));
  acc.visc_x += visc * rx;
  acc.visc_y += visc * ry;

  // Turbulence closure (header; Morris, Fox & Zhu 1997): every pair, both velocity components.
  if constexpr (Turbulent) {
    const T turb = (i.nud + nudj) / i.d * VF * r2 / (r2 + T(0.01) * h_ij * h_ij);
    acc.turb_x += turb * ux;
    acc.turb_y += turb * uy;
  }
}

}  // namespace

RegionModel::RegionModel(std::vector<RegionSetup> regions, Solver2DConfig config)
    : regions_(std::move(regions)), config_(config), store_("particles2d", make_registry()),
      search_(2, config.sort), lattice_inv_lbar_(1 / lattice_lbar<2>(config.h_factor)) {
  const FieldRegistry& reg = store_.registry();
  f_.x = reg.require("x");
  f_.y = reg.require("y");
  f_.h = reg.require("h");
  f_.V = reg.require("V");
  f_.d = reg.require("d");
  f_.u = reg.require("u");
  f_.v = reg.require("v");
  f_.level = reg.require("level");
  f_.c = reg.require("c");
  f_.P = reg.require("P");
  f_.phi = reg.require("phi");
  f_.zb = reg.require("zb");
  f_.inv_lbar = reg.require("inv_lbar");
  f_.Axx = reg.require("Axx");
  f_.Axy = reg.require("Axy");
  f_.Ayy = reg.require("Ayy");
  f_.gx = reg.require("gx");
  f_.gy = reg.require("gy");
  f_.one_sided = reg.require("one_sided");
  f_.shore = reg.require("shore");
  f_.kind = reg.require("kind");
  f_.region = reg.require("region");
  f_.nud = reg.require("nud");
  f_.m = reg.require("m");
  f_.div = reg.require("div");
  f_.x0 = reg.require("x0");
  f_.y0 = reg.require("y0");
  f_.u0 = reg.require("u0");
  f_.v0 = reg.require("v0");
  f_.d0 = reg.require("d0");
  f_.dudt = reg.require("dudt");
  f_.dvdt = reg.require("dvdt");
  f_.dddt = reg.require("dddt");
  f_.manning = reg.require("manning");
  f_.nx = reg.require("nx");
  f_.ny = reg.require("ny");
  f_.no_slip = reg.require("no_slip");
  f_.corner = reg.require("corner");
  f_.speed = reg.require("speed");
  f_.parent = reg.require("parent");
  f_.image = reg.require("image");
  f_.qx = reg.require("qx");
  f_.qy = reg.require("qy");
  f_.wall_a = reg.require("wall_a");
  f_.cell = reg.require("cell");
  f_.cell_next = reg.require("cell_next");
  f_.fill_error = reg.require("fill_error");
  f_.shift_gx = reg.require("shift_gx");
  f_.shift_gy = reg.require("shift_gy");
  f_.shift_gu = reg.require("shift_gu");
  f_.shift_gv = reg.require("shift_gv");
  f_.shift_edge = reg.require("shift_edge");
  f_.shift_weight = reg.require("shift_weight");

  if (regions_.empty()) throw InputError("2D model: no region");
  for (std::size_t r = 0; r < regions_.size(); ++r) {
    for (std::size_t q = 0; q < r; ++q)
      if (regions_[q].name == regions_[r].name) throw InputError("two regions are named '" + regions_[r].name + "'");
    if (!regions_[r].domain || !regions_[r].bed) throw InputError("region '" + regions_[r].name + "' lacks a domain or a bed");
    h_floor_.push_back(0.5 * config_.h_factor * regions_[r].spacing);
    mirror_walls_.emplace_back();
    repellent_.emplace_back();
    for (const WallSetup& w : regions_[r].walls) mirror_walls_.back().push_back(w.kind == WallKind::mirror);
    region_has_mirror_.push_back(std::find(mirror_walls_.back().begin(), mirror_walls_.back().end(), true) !=
                                 mirror_walls_.back().end());
    has_mirror_ = has_mirror_ || region_has_mirror_.back();
    for (const WallSetup& w : regions_[r].walls) {
      if (w.kind != WallKind::repellent) continue;
      has_repellent_ = true;
      // The wall force is normal to a straight wall by symmetry: it has no tangential part.
      if (w.no_slip) throw InputError("region '" + regions_[r].name + "': repellent walls are free slip only (slip = \"no_slip\" needs wall = \"dummy\" or \"mirror\")");
    }
  }
  for (std::size_t r = 0; r < regions_.size(); ++r) {
    const geometry::Outline& outer = regions_[r].domain->outer();
    for (const OpenEdgeSetup& open : regions_[r].open_edges) {
      const std::string where = "region '" + regions_[r].name + "', boundary '" + open.condition.name + "': ";
      if (open.edge >= outer.edges().size())
        throw InputError(where + "the outline has no edge " + std::to_string(open.edge));
      const geometry::Edge& e = outer.edges()[open.edge];
      if (e.arc) throw InputError(where + "edge " + std::to_string(open.edge) + " is an arc; open boundaries need a straight edge");
      if (!regions_[r].walls.empty() && regions_[r].walls[0].kind != WallKind::dummy)
        throw InputError(where + "open boundaries need wall = \"dummy\" on the region's outline");
      for (const OpenSegment& other : segments_)
        if (other.region == r && other.edge == open.edge)
          throw InputError(where + "edge " + std::to_string(open.edge) + " already has a boundary");
      OpenSegment seg;
      seg.region = r;
      seg.edge = open.edge;
      seg.condition = &open.condition;
      seg.start = e.a;
      seg.length = e.length();
      seg.tangent = {(e.b[0] - e.a[0]) / seg.length, (e.b[1] - e.a[1]) / seg.length};
      // Outward: against the wall normal, which points into the water.
      const auto hit = regions_[r].domain->nearest_wall({0.5 * (e.a[0] + e.b[0]), 0.5 * (e.a[1] + e.b[1])});
      seg.outward = {-hit.normal[0], -hit.normal[1]};
      seg.columns = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(seg.length / regions_[r].spacing)));
      seg.column_width = seg.length / static_cast<real>(seg.columns);
      for (auto* v : {&seg.depth, &seg.normal_velocity, &seg.tangential_velocity}) v->assign(seg.columns, 0);
      for (std::size_t c = 0; c < seg.columns; ++c) {
        const real a = (static_cast<real>(c) + 0.5) * seg.column_width;
        seg.column_bed.push_back(regions_[r].bed->elevation(seg.start[0] + a * seg.tangent[0], seg.start[1] + a * seg.tangent[1]));
      }
      seg.conveyors.resize(seg.columns);
      seg.memory.resize(seg.columns);
      seg.port.spacing = regions_[r].spacing;
      segments_.push_back(std::move(seg));
    }
  }
  for (std::size_t r = 0; r < regions_.size(); ++r) place_particles(r);

  real h_max = 0;
  fluid_count_ = 0;
  for (std::size_t i = 0; i < store_.size(); ++i) {
    h_max = std::max(h_max, store_.data(f_.h)[i]);
    if (!is_wall(i)) ++fluid_count_;
  }
  if (fluid_count_ == 0) throw InputError("2D model: the initial state has no water (no particles)");
  h_cap_ = config_.h_cap_factor * h_max;
  for (std::size_t r = 0; r < regions_.size(); ++r) place_open_boundary_walls(r);
  // Splitting stops at a thousandth of the largest initial volume (about four generations).
  for (std::size_t i = 0; i < store_.size(); ++i)
    if (!is_wall(i)) min_split_volume_ = std::max(min_split_volume_, 1e-3 * store_.data(f_.m)[i]);
  search_ = NeighbourSearch(2, SortPolicy{config_.sort.every_steps, config_.sort.skin_fraction, h_cap_,
                                          config_.sort.h_growth});
}

RegionModel::~RegionModel() = default;
RegionModel::RegionModel(RegionModel&&) noexcept = default;

std::size_t RegionModel::region_index(const std::string& name) const {
  for (std::size_t r = 0; r < regions_.size(); ++r)
    if (regions_[r].name == name) return r;
  throw InputError("no region named '" + name + "'");
}

void RegionModel::set_lattice_moments(std::size_t i) {
  // A particle without moments of its own yet (a dummy, a buffer; fluid until its first pass):
  // those of a full lattice support (sph/lattice_renormalisation.hpp). Its inv_lbar is not set:
  // only fluid particles' is read (pass_repellent_walls), after their own moments pass.
  store_.data(f_.Axx)[i] = store_.data(f_.Ayy)[i] = 1 / lattice_inv_lbar_;
  store_.data(f_.Axy)[i] = 0;
}

void RegionModel::place_particles(std::size_t r) {
  const RegionSetup& setup = regions_[r];
  const geometry::Domain& domain = *setup.domain;
  const Bed2D& bed = *setup.bed;
  const real dx = setup.spacing;
  const auto box = domain.bounding_box();
  // Fluid: lattice nodes inside the domain (half a spacing clear of every wall) where the
  // initial water has depth; each carries the water of its cell. Uniform layout: one lattice
  // of spacing dx. Equal-mass layout: each piece given by a depth gets its own lattice of
  // spacing about dx sqrt(d_max / d) (equal volumes, the usual SPH start, MODEL.md section 3),
  // still half a dx clear of the walls; pieces given by a level keep dx. A piece's lattice is
  // fitted to its box (the piece's polygon's, within the domain's): a whole number of cells
  // along each side, each cell's spacing stretched by less than half of one. Unfitted, the
  // dam break's shallow side at 3.16 m left 2.6 m of its 20 m width bare beside one wall, so
  // it held 5 % too little water, which flowed into the gap once anything moved
  // (cases/dambreak_channel_2d/README.md).
  struct Seed {
    geometry::Point p;
    real d;
    std::array<real, 2> velocity;
    std::array<real, 2> cell;  ///< the lattice cell's sides
  };
  std::vector<Seed> seeds;
  auto piece_state = [&](const InitialWater2D& piece, geometry::Point p) {
    const real r2 = (p[0] - piece.level_centre[0]) * (p[0] - piece.level_centre[0]) +
                    (p[1] - piece.level_centre[1]) * (p[1] - piece.level_centre[1]);
    return piece.depth ? *piece.depth
                       : std::max(real(0), *piece.level + piece.level_curvature * r2 - bed.elevation(p[0], p[1]));
  };
  // The piece that sets the water at p: the last one covering it (later entries win).
  auto last_piece = [&](geometry::Point p) -> std::ptrdiff_t {
    for (std::ptrdiff_t k = static_cast<std::ptrdiff_t>(setup.initial.size()) - 1; k >= 0; --k)
      if (!setup.initial[k].polygon || setup.initial[k].polygon->contains(p)) return k;
    return -1;
  };
  real d_max = 0;
  for (const InitialWater2D& piece : setup.initial)
    if (piece.depth) d_max = std::max(d_max, *piece.depth);
  if (setup.equal_mass && d_max > 0) {
    for (std::size_t k = 0; k < setup.initial.size(); ++k) {
      const InitialWater2D& piece = setup.initial[k];
      const real spacing = piece.depth && *piece.depth > 0 ? dx * std::sqrt(d_max / *piece.depth) : dx;
      const geometry::Outline* fill = piece.polygon ? &*piece.polygon : nullptr;
      const std::array<geometry::Point, 2> piece_box = domain.lattice_box(fill);
      std::array<real, 2> fitted{spacing, spacing};
      for (int a = 0; a < 2; ++a)
        if (const real extent = piece_box[1][a] - piece_box[0][a]; extent > 0)
          fitted[a] = extent / std::max(real(1), std::round(extent / spacing));
      // Half a fitted cell from the walls is the lattice's own first row: a fit a little finer
      // than dx must not lose it to a clearance of dx / 2 (it did: at dx = 0.35 m the dam break's
      // 10 m water lost its column along the upstream wall, 70 m^3).
      const real clearance = real(0.5) * std::min({dx, fitted[0], fitted[1]});
      for (const geometry::Point& p : domain.lattice_points(fitted, piece_box[0], fill, clearance)) {
        if (last_piece(p) != static_cast<std::ptrdiff_t>(k)) continue;
        const real depth = piece_state(piece, p);
        if (depth > 0) seeds.push_back({p, depth, piece.velocity, fitted});
      }
    }
  } else {
    for (const geometry::Point& p : domain.lattice_points(dx, box[0])) {
      const std::ptrdiff_t k = last_piece(p);
      if (k < 0) continue;
      const real depth = piece_state(setup.initial[k], p);
      if (depth > 0) seeds.push_back({p, depth, setup.initial[k].velocity, {dx, dx}});
    }
  }
  const std::size_t first = store_.append(seeds.size());
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    const std::size_t i = first + k;
    const auto [sx, sy] = seeds[k].cell;
    store_.data(f_.x)[i] = seeds[k].p[0];
    store_.data(f_.y)[i] = seeds[k].p[1];
    store_.data(f_.d)[i] = seeds[k].d;
    store_.data(f_.m)[i] = seeds[k].d * sx * sy;
    store_.data(f_.V)[i] = sx * sy;
    store_.data(f_.u)[i] = seeds[k].velocity[0];
    store_.data(f_.v)[i] = seeds[k].velocity[1];
    store_.data(f_.h)[i] = config_.h_factor * std::sqrt(sx * sy);
    store_.data(f_.kind)[i] = fluid_kind;
    store_.data(f_.region)[i] = static_cast<real>(r);
    store_.data(f_.manning)[i] = setup.manning;
    set_lattice_moments(i);
  }
  // Dummy wall particles (fixed; their state is interpolated from the fluid every pass), for
  // the walls that use them.
  auto kind_of_wall = [&](std::size_t w) { return w < setup.walls.size() ? setup.walls[w].kind : WallKind::dummy; };
  auto walls = domain.wall_particles(dx, setup.wall_layers);
  std::erase_if(walls, [&](const geometry::Domain::WallParticle& w) { return kind_of_wall(w.wall) != WallKind::dummy; });
  // No wall on an open edge: drop the dummies whose wall point lies on it (its own layers and
  // the corner fills at its ends; place_open_boundary_walls continues the side walls instead).
  for (const OpenSegment& seg : segments_) {
    if (seg.region != r) continue;
    std::erase_if(walls, [&](const geometry::Domain::WallParticle& w) {
      if (w.wall != 0) return false;
      const real qx = w.wall_point[0] - seg.start[0], qy = w.wall_point[1] - seg.start[1];
      const real along = qx * seg.tangent[0] + qy * seg.tangent[1];
      const real off = qx * seg.outward[0] + qy * seg.outward[1];
      return std::abs(off) <= 1e-9 * seg.length && along >= -1e-9 * seg.length && along <= seg.length * (1 + 1e-9);
    });
  }
  const std::size_t first_wall = store_.append(walls.size());
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const std::size_t i = first_wall + k;
    const auto& w = walls[k];
    store_.data(f_.x)[i] = w.position[0];
    store_.data(f_.y)[i] = w.position[1];
    store_.data(f_.V)[i] = dx * dx;
    store_.data(f_.h)[i] = config_.h_factor * dx;
    store_.data(f_.d)[i] = 0;
    store_.data(f_.m)[i] = 0;
    store_.data(f_.zb)[i] = bed.elevation(w.position[0], w.position[1]);
    store_.data(f_.level)[i] = store_.data(f_.zb)[i];
    store_.data(f_.kind)[i] = wall_kind;
    store_.data(f_.region)[i] = static_cast<real>(r);
    store_.data(f_.nx)[i] = w.normal[0];
    store_.data(f_.ny)[i] = w.normal[1];
    store_.data(f_.no_slip)[i] = w.wall < setup.walls.size() && setup.walls[w.wall].no_slip ? 1 : 0;
    store_.data(f_.corner)[i] = w.shared ? 1 : 0;
    set_lattice_moments(i);
  }
  // Repellent particles: one line on every repellent wall, the midpoints of equal parts about
  // db = dx / repellent_per_spacing long of each edge (a midpoint rule for the line integrals
  // of pass_repellent_walls; corners need nothing more: the void beyond two edges is bounded
  // by them).
  // The barrier's scale c^2 is fixed, from the region's deepest initial water: a force that
  // depends on position only is conservative.
  real d_deepest = 0;
  for (const Seed& seed : seeds) d_deepest = std::max(d_deepest, seed.d);
  const real c_barrier = std::sqrt(config_.gravity * d_deepest);
  struct LinePoint {
    geometry::Point p, normal;
    real length;
  };
  std::vector<LinePoint> line;
  for (std::size_t w = 0; w <= domain.islands().size(); ++w) {
    if (kind_of_wall(w) != WallKind::repellent) continue;
    const geometry::Outline& outline = w == 0 ? domain.outer() : domain.islands()[w - 1];
    // Water side = side x the left normal of the edge direction (as geometry::Domain).
    const real side = (outline.signed_area() > 0 ? 1 : -1) * (w == 0 ? 1 : -1);
    for (const geometry::Edge& e : outline.edges()) {
      const auto parts = std::max<long>(1, std::lround(e.length() * repellent_per_spacing / dx));
      for (long k = 0; k < parts; ++k) {
        const real t = (static_cast<real>(k) + real(0.5)) / static_cast<real>(parts);
        const geometry::Point tangent = e.tangent(t);
        line.push_back({e.at(t), {-side * tangent[1], side * tangent[0]}, e.length() / static_cast<real>(parts)});
      }
    }
  }
  if (line.empty()) return;
  // Bin them once (they never move) in cells of a spacing, over the region's bounding box.
  RepellentLine& wall = repellent_[r];
  wall.h_w = 0.5 * repellent_range * dx;  // the barrier reaches 2 h_w
  wall.c2 = c_barrier * c_barrier;
  wall.cell = dx;
  wall.x0 = box[0][0] - dx;
  wall.y0 = box[0][1] - dx;
  wall.columns = static_cast<std::int64_t>(std::ceil((box[1][0] - wall.x0) / dx)) + 2;
  wall.rows = static_cast<std::int64_t>(std::ceil((box[1][1] - wall.y0) / dx)) + 2;
  auto cell_of = [&](const LinePoint& q) {
    const auto cx = std::clamp<std::int64_t>(static_cast<std::int64_t>((q.p[0] - wall.x0) / dx), 0, wall.columns - 1);
    const auto cy = std::clamp<std::int64_t>(static_cast<std::int64_t>((q.p[1] - wall.y0) / dx), 0, wall.rows - 1);
    return static_cast<std::size_t>(cy * wall.columns + cx);
  };
  wall.cell_start.assign(static_cast<std::size_t>(wall.columns * wall.rows) + 1, 0);
  for (const LinePoint& q : line) ++wall.cell_start[cell_of(q) + 1];
  for (std::size_t k = 1; k < wall.cell_start.size(); ++k) wall.cell_start[k] += wall.cell_start[k - 1];
  std::vector<std::uint32_t> fill(wall.cell_start.begin(), wall.cell_start.end() - 1);
  for (auto* v : {&wall.x, &wall.y, &wall.nx, &wall.ny, &wall.length}) v->resize(line.size());
  for (const LinePoint& q : line) {
    const std::uint32_t k = fill[cell_of(q)]++;
    wall.x[k] = q.p[0];
    wall.y[k] = q.p[1];
    wall.nx[k] = q.normal[0];
    wall.ny[k] = q.normal[1];
    wall.length[k] = q.length;
  }
}

void RegionModel::split_thin_particles() {
  // Hexagonal splitting (Vacondio, Rogers & Stansby 2012, IJNMF 69:1377): a daughter at the
  // centre with 0.155 of the volume and six at distance 0.4 h on a hexagon with 0.1408 each,
  // all with the parent's velocity and depth (volume, momentum and centroid are kept). Not at
  // a shore, where daughters would spread up the dry slope; a daughter that would land beyond
  // a wall stays at the centre.
  constexpr real centre_share = 0.155, outer_share = (1 - centre_share) / 6;
  const std::size_t n = store_.size();
  const real *m = store_.data(f_.m), *d = store_.data(f_.d), *shore = store_.data(f_.shore);
  std::vector<ParticleIndex> thin;
  for (std::size_t i = 0; i < n; ++i)
    if (!is_wall(i) && config_.h_factor * std::sqrt(m[i] / d[i]) > h_cap_ && m[i] > min_split_volume_ && shore[i] < 0.5)
      thin.push_back(static_cast<ParticleIndex>(i));
  if (thin.empty()) return;
  std::vector<ParticleIndex> sources;
  sources.reserve(6 * thin.size());
  for (ParticleIndex p : thin)
    for (int k = 0; k < 6; ++k) sources.push_back(p);
  const std::size_t first = store_.append_copies(sources);
  real *x = store_.data(f_.x), *y = store_.data(f_.y), *mass = store_.data(f_.m), *h = store_.data(f_.h);
  for (std::size_t q = 0; q < thin.size(); ++q) {
    const std::size_t parent = thin[q];
    const geometry::Domain& domain = *regions_[region_of(parent)].domain;
    const real spread = 0.4 * h_cap_;  // epsilon h, with the parent's (capped) h
    const real m_parent = mass[parent];
    for (int k = 0; k < 6; ++k) {
      const std::size_t child = first + 6 * q + static_cast<std::size_t>(k);
      const real angle = static_cast<real>(k) * std::numbers::pi_v<real> / 3;
      const real cx = x[parent] + spread * std::cos(angle), cy = y[parent] + spread * std::sin(angle);
      if (domain.contains({cx, cy})) {
        x[child] = cx;
        y[child] = cy;
      }  // else it stays on the parent
      mass[child] = outer_share * m_parent;
    }
    mass[parent] = centre_share * m_parent;
  }
  for (std::size_t i = 0; i < store_.size(); ++i)
    if (!is_wall(i)) h[i] = std::min(std::max(config_.h_factor * std::sqrt(mass[i] / store_.data(f_.d)[i]), h_floor_[region_of(i)]), h_cap_);
  fluid_count_ += 6 * thin.size();
  split_count_ += thin.size();
}

void RegionModel::regenerate_mirror_ghosts(real range) {
  // Old ghosts go at the coming sort; new ones are appended with their parent's index.
  const std::size_t n = store_.size();
  const real* kind = store_.data(f_.kind);
  for (std::size_t i = 0; i < n; ++i)
    if (kind[i] == mirror_kind) store_.mark_for_removal(i);
  struct Ghost {
    std::size_t parent;
    geometry::Domain::MirrorImage image;
  };
  std::vector<Ghost> ghosts;
  const real *x = store_.data(f_.x), *y = store_.data(f_.y);
  for (std::size_t i = 0; i < n; ++i) {
    if (kind[i] != fluid_kind) continue;
    const std::size_t r = region_of(i);
    if (!region_has_mirror_[r]) continue;
    const geometry::Domain& domain = *regions_[r].domain;
    if (!(domain.nearest_wall({x[i], y[i]}).distance < range)) continue;
    for (const auto& image : domain.mirror_images({x[i], y[i]}, range, mirror_walls_[r])) ghosts.push_back({i, image});
  }
  if (ghosts.empty()) return;
  const std::size_t first = store_.append(ghosts.size());
  for (std::size_t k = 0; k < ghosts.size(); ++k) {
    const std::size_t g = first + k, p = ghosts[k].parent;
    const auto& image = ghosts[k].image;
    const std::size_t r = region_of(p);
    store_.data(f_.kind)[g] = mirror_kind;
    store_.data(f_.region)[g] = static_cast<real>(r);
    store_.data(f_.parent)[g] = static_cast<real>(p);
    store_.data(f_.h)[g] = store_.data(f_.h)[p];  // the grid is sized before the ghosts' first refresh
    store_.data(f_.nx)[g] = image.normal[0];
    store_.data(f_.ny)[g] = image.normal[1];
    store_.data(f_.no_slip)[g] = image.wall < regions_[r].walls.size() && regions_[r].walls[image.wall].no_slip ? 1 : 0;
    // The transform that maps the parent to its image, kept so the ghost follows it.
    const real px = store_.data(f_.x)[p], py = store_.data(f_.y)[p];
    // Both transforms go through the midpoint q of parent and image. An arc's radial image is
    // kept as the reflection in the arc's tangent there: exact at generation, and ghosts are
    // regenerated every step.
    store_.data(f_.image)[g] = image.point_symmetric ? 1 : 0;
    store_.data(f_.qx)[g] = 0.5 * (px + image.position[0]);
    store_.data(f_.qy)[g] = 0.5 * (py + image.position[1]);
    store_.data(f_.x)[g] = image.position[0];
    store_.data(f_.y)[g] = image.position[1];
  }
}

void RegionModel::remap_ghost_parents() {
  // After a sort the ghosts' parent field still holds pre-sort indices: map them through the
  // permutation the store just applied.
  const auto new_to_old = search_.grid().permutation();
  std::vector<ParticleIndex> old_to_new;
  std::size_t largest = 0;
  for (ParticleIndex o : new_to_old) largest = std::max<std::size_t>(largest, o);
  old_to_new.assign(largest + 1, no_particle);
  for (std::size_t k = 0; k < new_to_old.size(); ++k) old_to_new[new_to_old[k]] = static_cast<ParticleIndex>(k);
  real* parent = store_.data(f_.parent);
  const real* kind = store_.data(f_.kind);
  for (std::size_t i = 0; i < store_.size(); ++i)
    if (kind[i] == mirror_kind) parent[i] = static_cast<real>(old_to_new[static_cast<std::size_t>(parent[i])]);
}

void RegionModel::refresh_mirror_ghosts(bool derived) {
  // A ghost carries its parent's state, mirrored: position and velocity by the ghost's
  // transform (plane: reflection in the line through q with normal n; point: through q),
  // the surface slope likewise; depth, volume, level, bed and the edge measures unchanged.
  const std::size_t n = store_.size();
  real *x = store_.data(f_.x), *y = store_.data(f_.y), *u = store_.data(f_.u), *v = store_.data(f_.v);
  const real *kind = store_.data(f_.kind), *parent = store_.data(f_.parent), *image = store_.data(f_.image);
  const real *qx = store_.data(f_.qx), *qy = store_.data(f_.qy), *nx = store_.data(f_.nx), *ny = store_.data(f_.ny);
  const real* no_slip = store_.data(f_.no_slip);
  auto mirror_vector = [&](std::size_t g, real& a, real& b) {
    if (image[g] == 1) {
      a = -a;
      b = -b;
    } else {
      const real an = a * nx[g] + b * ny[g];
      a -= 2 * an * nx[g];
      b -= 2 * an * ny[g];
    }
  };
  for (std::size_t g = 0; g < n; ++g) {
    if (kind[g] != mirror_kind) continue;
    const auto p = static_cast<std::size_t>(parent[g]);
    if (!derived) {
      if (image[g] == 1) {
        x[g] = 2 * qx[g] - x[p];
        y[g] = 2 * qy[g] - y[p];
      } else {
        const real along = (x[p] - qx[g]) * nx[g] + (y[p] - qy[g]) * ny[g];
        x[g] = x[p] - 2 * along * nx[g];
        y[g] = y[p] - 2 * along * ny[g];
      }
      real ug = u[p], vg = v[p];
      if (no_slip[g] != 0) {
        ug = -ug;
        vg = -vg;
      } else {
        mirror_vector(g, ug, vg);
      }
      u[g] = ug;
      v[g] = vg;
      for (FieldId f : {f_.d, f_.V, f_.m, f_.h, f_.level, f_.zb, f_.c, f_.P}) store_.data(f)[g] = store_.data(f)[p];
    } else {
      real gxg = store_.data(f_.gx)[p], gyg = store_.data(f_.gy)[p];
      mirror_vector(g, gxg, gyg);
      store_.data(f_.gx)[g] = gxg;
      store_.data(f_.gy)[g] = gyg;
      for (FieldId f : {f_.one_sided, f_.shore, f_.phi}) store_.data(f)[g] = store_.data(f)[p];
      // The moment matrix mirrored as R A R: R applied to A's columns, then to the rows of R A.
      real c1x = store_.data(f_.Axx)[p], c1y = store_.data(f_.Axy)[p];
      real c2x = store_.data(f_.Axy)[p], c2y = store_.data(f_.Ayy)[p];
      mirror_vector(g, c1x, c1y);
      mirror_vector(g, c2x, c2y);
      mirror_vector(g, c1x, c2x);  // row 1 of R A: (c1x, c2x)
      mirror_vector(g, c1y, c2y);  // row 2
      store_.data(f_.Axx)[g] = c1x;
      store_.data(f_.Axy)[g] = c2x;
      store_.data(f_.Ayy)[g] = c2y;
    }
  }
}

void RegionModel::pass_repellent_walls() {
  // Two forces from each repellent particle b (db long, normal n_b into the water) on fluid a:
  //  * the missing pressure (Monaghan & Kos 1999: the boundary force stands for the pressure of
  //    the particles the wall lacks). The regulariser 2 phi_a P_a / d_a of pass_rates, summed
  //    over a kernel support cut by the wall, pushes a into the void; the wall returns the
  //    regulariser of the particles the void would hold as the lattice sees it: rows at
  //    (k + 1/2) s_a behind each boundary particle (s_a = sqrt(V_a), a's own spacing), continuous
  //    along the wall (the line's midpoint sum, area s_a db each):
  //      -phi_a g d_a lbar_a^-1 sum_b sum_k s_a db F(r_av, h_a) r_av,  v = b - (k + 1/2) s_a n_b.
  //    (The continuum value, a line integral of W by the divergence theorem, misses the first
  //    rows' discrete sums by 2 % and 40 %; these rows match them within 0.3 %.) Zero at rest
  //    (phi = 0), the lake stays exactly at rest.
  //  * a barrier against close approach (Monaghan & Kajtar 2009, eq. 3.1, with Monaghan & Kos's
  //    scale c^2): c^2 h_w db r_ab W(r_ab, h_w) / r_ab^2 within 2 h_w = half a spacing, so zero
  //    on the initial lattice; c is fixed (the region's deepest initial water): it conserves energy.
  // A gather per fluid particle over the fixed cell list, scalar (only particles next to a wall
  // find any).
  const std::size_t n = store_.size();
  const real g = config_.gravity;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    const real *x = store_.data(f_.x), *y = store_.data(f_.y), *h = store_.data(f_.h), *kind = store_.data(f_.kind);
    const real *phi = store_.data(f_.phi), *d = store_.data(f_.d), *inv_lbar = store_.data(f_.inv_lbar);
    const real* V = store_.data(f_.V);
    real *dudt = store_.data(f_.dudt), *dvdt = store_.data(f_.dvdt), *wall_a = store_.data(f_.wall_a);
    for (std::size_t a = range.begin(); a != range.end(); ++a) {
      wall_a[a] = 0;
      if (kind[a] != fluid_kind) continue;
      const RepellentLine& wall = repellent_[region_of(a)];
      if (wall.x.empty()) continue;
      const real reach = 2 * h[a], inv_h = 1 / h[a], spacing = std::sqrt(V[a]), inv_hw = 1 / wall.h_w, reach_w2 = 4 * wall.h_w * wall.h_w;
      const auto lo_x = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((x[a] - reach - wall.x0) / wall.cell)));
      const auto hi_x = std::min<std::int64_t>(wall.columns - 1, static_cast<std::int64_t>(std::floor((x[a] + reach - wall.x0) / wall.cell)));
      const auto lo_y = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((y[a] - reach - wall.y0) / wall.cell)));
      const auto hi_y = std::min<std::int64_t>(wall.rows - 1, static_cast<std::int64_t>(std::floor((y[a] + reach - wall.y0) / wall.cell)));
      real pressure_x = 0, pressure_y = 0, barrier_x = 0, barrier_y = 0;
      for (std::int64_t cy = lo_y; cy <= hi_y; ++cy) {
        const auto row = static_cast<std::size_t>(cy * wall.columns);
        for (std::uint32_t b = wall.cell_start[row + static_cast<std::size_t>(lo_x)];
             b < wall.cell_start[row + static_cast<std::size_t>(hi_x) + 1]; ++b) {
          const real rx = x[a] - wall.x[b], ry = y[a] - wall.y[b], r2 = rx * rx + ry * ry;
          if (!(r2 < reach * reach)) continue;
          for (real behind = real(0.5) * spacing; behind < reach; behind += spacing) {
            const real vx = rx + behind * wall.nx[b], vy = ry + behind * wall.ny[b];  // r_a - r_v
            const real rv = std::sqrt(vx * vx + vy * vy);
            if (!(rv < reach)) break;
            const real VF = spacing * wall.length[b] * Kernel::gradient_factor(rv, inv_h);
            pressure_x -= VF * vx;
            pressure_y -= VF * vy;
          }
          if (!(r2 < reach_w2)) continue;
          const real r = std::sqrt(r2);
          // A particle on a repellent particle (r -> 0) is caught by the reflection, not here.
          const real f = wall.length[b] * Kernel::value(r, inv_hw) / std::max(r2, real(1e-4) * wall.h_w * wall.h_w);
          barrier_x += f * rx;
          barrier_y += f * ry;
        }
      }
      const real pressure = phi[a] * g * d[a] * inv_lbar[a], barrier = wall.c2 * wall.h_w;
      dudt[a] += pressure * pressure_x + barrier * barrier_x;
      dvdt[a] += pressure * pressure_y + barrier * barrier_y;
      wall_a[a] = barrier * planar_length(barrier_x, barrier_y);
    }
  });
}

void RegionModel::update_neighbours(real lookahead) {
  // The smoothing lengths the particles want (before the grid's clamp) size the grid, with
  // either depth method (as in 1D: cells sized from the clamped h shrink with the clamp).
  if (config_.split_thin && !config_.depth_by_summation) split_thin_particles();
  // One pass: the h the fluid wants, the dummies' fixed h (mirror ghosts carry a fluid
  // particle's h), and the fluid's current largest h for the ghosts' reach.
  const std::size_t n = store_.size();
  const real *m = store_.data(f_.m), *d = store_.data(f_.d), *h = store_.data(f_.h), *kind = store_.data(f_.kind);
  real wanted = 0, h_fluid = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (kind[i] == fluid_kind) {
      wanted = std::max(wanted, std::max(config_.h_factor * std::sqrt(m[i] / d[i]), h_floor_[region_of(i)]));
      h_fluid = std::max(h_fluid, h[i]);
    } else if (kind[i] == wall_kind) {
      wanted = std::max(wanted, h[i]);
    }
  }
  // Ghosts for every fluid particle within a (capped) kernel support plus the step's motion.
  if (has_mirror_) regenerate_mirror_ghosts(2 * std::min(h_fluid * (1 + config_.sort.h_growth), h_cap_) + 2 * lookahead);
  const bool sorted =
      search_.update(store_, f_.x, f_.y, f_.h, lookahead, std::min(wanted, h_cap_));
  if (sorted && has_mirror_) remap_ghost_parents();
}

void RegionModel::derive_particle_state(std::span<const std::size_t> only) {
  const real g = config_.gravity;
  const real h_limit = std::min(h_cap_, search_.h_limit());
  real *x = store_.data(f_.x), *y = store_.data(f_.y), *d = store_.data(f_.d), *m = store_.data(f_.m);
  real *zb = store_.data(f_.zb), *level = store_.data(f_.level), *c = store_.data(f_.c), *P = store_.data(f_.P);
  real *V = store_.data(f_.V), *h = store_.data(f_.h);
  const real* kind = store_.data(f_.kind);
  const auto one = [&](std::size_t i) {
    if (kind[i] == wall_kind || kind[i] == mirror_kind) return;  // fluid and buffer
    const std::size_t r = region_of(i);
    const Bed2D& bed = *regions_[r].bed;
    zb[i] = bed.is_flat() ? bed.elevation(0, 0) : bed.elevation(x[i], y[i]);
    level[i] = zb[i] + d[i];
    c[i] = std::sqrt(g * d[i]);
    P[i] = 0.5 * g * d[i] * d[i];
    V[i] = m[i] / d[i];
    if (!config_.depth_by_summation) h[i] = std::min(std::max(config_.h_factor * std::sqrt(V[i]), h_floor_[r]), h_limit);
  };
  if (!only.empty()) {
    for (std::size_t i : only) one(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, store_.size(), 1024),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) one(i);
                    });
}

namespace {

/// How far a kernel of smoothing length h reaches, a hair past its support: the margin covers
/// the rounding of r and q inside the kernels, so nothing skipped beyond it could have had a
/// kernel value above zero (the pair passes' and the samples' skips are bit-identical).
template <class T>
inline T kernel_reach(const T& h) noexcept { return T(Kernel::support) * h * T(1 + 1e-12); }

}  // namespace

template <class T>
void RegionModel::pass_wall_state() {
  // Dummy particles (Adami et al. 2012, in level form): Shepard-interpolated fluid level, depth
  // down to the dummy's own bed, mirrored velocity.
  const real g = config_.gravity;
  const real *x = store_.data(f_.x), *y = store_.data(f_.y), *V = store_.data(f_.V), *h = store_.data(f_.h);
  const real *kind = store_.data(f_.kind), *region = store_.data(f_.region), *zb = store_.data(f_.zb);
  const real *nx = store_.data(f_.nx), *ny = store_.data(f_.ny), *no_slip = store_.data(f_.no_slip);
  const real* corner = store_.data(f_.corner);
  real *u = store_.data(f_.u), *v = store_.data(f_.v), *level = store_.data(f_.level), *d = store_.data(f_.d);
  real *c = store_.data(f_.c), *P = store_.data(f_.P), *m = store_.data(f_.m);
  // Fluid state is read, dummy state written: two buffers would be cleaner, but no dummy
  // reads another dummy (the pair body masks them out), so in-place is race-free.
  parallel_for_particles(search_.grid(), [&](ParticleIndex i, std::span<const IndexRange> candidates) {
    if (kind[i] != wall_kind) return;
    ParticleI<T> pi{};
    pi.x = T(x[i]);
    pi.y = T(y[i]);
    pi.h = T(h[i]);
    pi.region = T(region[i]);
    WallSums<T> acc;
    for_each_candidate_within_2d<T>(candidates, x, y, h, x[i], y[i], h[i], Kernel::support, [&](std::size_t j, const auto& lanes) {
      // A batch of the walls' own particles (next to a wall, most of a dummy's candidates: the
      // sort keeps a cell's water before its dummies) would add exact zeros: skipped.
      const T kj = load_at<T>(kind, j);
      const auto water = lanes && (kj == T(fluid_kind) || kj == T(buffer_kind));
      if constexpr (std::is_same_v<T, real>) {
        if (!water) return;
      } else if (!xsimd::any(water)) {
        return;
      }
      wall_pair(acc, pi, load_at<T>(x, j), load_at<T>(y, j), load_at<T>(V, j), load_at<T>(h, j), load_at<T>(u, j),
                load_at<T>(v, j), load_at<T>(level, j), kj, load_at<T>(region, j), lanes);
    });
    // Within a pair mean's support of some water, the dummy takes its state as the rates pass
    // reads it. Beyond every such support a fluid particle may still read it in its moments
    // (level gradient, divergence) with its own larger h: the dummy then takes the state by that
    // fluid's own kernels. Left dry (level at the bed, at rest) it showed such water a wall of
    // no water, a level gradient at rest (an equal-mass layout's corners moved at t = 0:
    // tests/swe2d/test_region_model.cpp). Beyond both the dummy is dry and nothing reads it.
    real w = horizontal_sum(acc.w);
    real level_sum = horizontal_sum(acc.level), u_sum = horizontal_sum(acc.u), v_sum = horizontal_sum(acc.v);
    if (!(w > 1e-12)) {
      w = horizontal_sum(acc.reach_w);
      level_sum = horizontal_sum(acc.reach_level);
      u_sum = horizontal_sum(acc.reach_u);
      v_sum = horizontal_sum(acc.reach_v);
    }
    if (!(w > 1e-12)) {
      level[i] = zb[i];
      d[i] = 0;
      u[i] = v[i] = 0;
    } else {
      level[i] = level_sum / w;
      d[i] = std::max(level[i] - zb[i], real(0));
      const real uf = u_sum / w, vf = v_sum / w;
      if (corner[i] != 0) {
        // Behind two walls of different normals no single mirror fits both: mirrored for one
        // wall, the neighbouring channel's tangential velocity pointed straight at the water
        // beside the other wall (0.1-0.3 m/s at junction90's branch mouth, which piled that
        // still water 20 mm high: cases/junction90/README.md). Such a dummy keeps the wall's
        // own velocity, zero, as Adami et al.'s walls do in the continuity equation.
        u[i] = v[i] = 0;
      } else if (no_slip[i] != 0) {
        u[i] = -uf;
        v[i] = -vf;
      } else {
        const real un = uf * nx[i] + vf * ny[i];
        u[i] = uf - 2 * un * nx[i];
        v[i] = vf - 2 * un * ny[i];
      }
    }
    c[i] = std::sqrt(g * d[i]);
    P[i] = 0.5 * g * d[i] * d[i];
    m[i] = V[i] * d[i];
  });
}

template <class T, RegionModel::Consistency Consistent, bool Shifting>
void RegionModel::pass_kernel_moments() {
  const real *x = store_.data(f_.x), *y = store_.data(f_.y), *V = store_.data(f_.V), *h = store_.data(f_.h);
  const real *u = store_.data(f_.u), *v = store_.data(f_.v), *level = store_.data(f_.level), *d = store_.data(f_.d);
  const real *kind = store_.data(f_.kind), *region = store_.data(f_.region), *c = store_.data(f_.c);
  real *inv_lbar = store_.data(f_.inv_lbar), *div = store_.data(f_.div), *gx = store_.data(f_.gx),
       *gy = store_.data(f_.gy), *one_sided = store_.data(f_.one_sided), *shore = store_.data(f_.shore),
       *phi = store_.data(f_.phi);
  real *Axx = store_.data(f_.Axx), *Axy = store_.data(f_.Axy), *Ayy = store_.data(f_.Ayy);
  const real* cell = store_.data(f_.cell);
  real *cell_next = store_.data(f_.cell_next), *fill_error = store_.data(f_.fill_error);
  real *shift_gx = store_.data(f_.shift_gx), *shift_gy = store_.data(f_.shift_gy);
  real *shift_gu = store_.data(f_.shift_gu), *shift_gv = store_.data(f_.shift_gv);
  real *shift_edge = store_.data(f_.shift_edge), *shift_weight = store_.data(f_.shift_weight);
  if constexpr (Shifting) {
    // The shores as the last pass found them, for the neighbours' zone below (this pass
    // rewrites shore as it goes).
    const std::size_t n = store_.size();
    std::copy_n(shore, n, shift_edge);
  }
  parallel_for_particles(search_.grid(), [&](ParticleIndex i, std::span<const IndexRange> candidates) {
    // Only water has a cell: a particle that left it (water crossing into an open boundary's
    // buffer) must not lend its last one to its neighbours' sums.
    if constexpr (Consistent == Consistency::fill_and_cells)
      if (kind[i] != fluid_kind) cell_next[i] = 0;
    if (kind[i] != fluid_kind) return;
    ParticleI<T> pi{};
    pi.x = T(x[i]);
    pi.y = T(y[i]);
    pi.u = T(u[i]);
    pi.v = T(v[i]);
    pi.h = T(h[i]);
    pi.inv_h = T(1 / h[i]);
    pi.level = T(level[i]);
    pi.region = T(region[i]);
    MomentSums<T> acc;
    FillSums<T> fill;
    T edge_zone(0);  // shifting: the largest shore weight within 2 h_i
    // The power cell's generators: water (and its mirror images) within 2 h_i, nearest first.
    std::array<CellGenerator, max_cell_generators> generators;  // not zeroed: only the first generator_count are read
    std::size_t generator_count = 0;
    const real cell_reach = Kernel::support * h[i];
    for_each_candidate_within_2d<T>(candidates, x, y, h, x[i], y[i], h[i], Kernel::support, [&](std::size_t j, const auto& lanes) {
      constexpr bool with_fill = Consistent != Consistency::off;
      moment_pair<with_fill, Shifting>(acc, pi, load_at<T>(x, j), load_at<T>(y, j), load_at<T>(V, j), load_at<T>(u, j),
                             load_at<T>(v, j), load_at<T>(h, j), load_at<T>(level, j), load_at<T>(region, j), fill,
                             with_fill ? load_at<T>(cell, j) : T(0), lanes);
      if constexpr (Shifting) {
        const T rx = load_at<T>(x, j) - pi.x, ry = load_at<T>(y, j) - pi.y;
        const auto near = lanes && rx * rx + ry * ry < T(cell_reach * cell_reach);
        edge_zone = xsimd::max(edge_zone, select(near, load_at<T>(shift_edge, j), T(0)));
      }
      if constexpr (Consistent == Consistency::fill_and_cells) {
        const T rx = load_at<T>(x, j) - pi.x, ry = load_at<T>(y, j) - pi.y, r2 = rx * rx + ry * ry, k = load_at<T>(kind, j);
        unsigned bits = lane_bits(lanes && r2 < T(cell_reach * cell_reach) && r2 > T(0) && load_at<T>(region, j) == pi.region &&
                                  (k == T(fluid_kind) || k == T(mirror_kind)));
        if (bits == 0) return;
        alignas(64) real r2_lanes[batch_width<T>];
        if constexpr (std::is_same_v<T, real>) r2_lanes[0] = r2;
        else r2.store_aligned(r2_lanes);
        while (bits != 0) {
          const unsigned lane = static_cast<unsigned>(std::countr_zero(bits));
          bits &= bits - 1;
          if (generator_count < max_cell_generators) generators[generator_count] = {r2_lanes[lane], static_cast<std::uint32_t>(j + lane)};
          ++generator_count;  // past max_cell_generators: no cell (below)
        }
      }
    });
    // More generators than the buffer holds (a large particle among many small ones, at a
    // contact of unequal volumes): its nearest might be missing, so it has no cell.
    if constexpr (Consistent == Consistency::fill_and_cells)
      cell_next[i] = generator_count <= max_cell_generators ? power_cell_area(i, std::span(generators.data(), generator_count)) / V[i] : 0;
    const real mxx = horizontal_sum(acc.mxx), mxy = horizontal_sum(acc.mxy), myy = horizontal_sum(acc.myy);
    // M is about the identity inside the water and about half of it at a straight edge; where it
    // is ill-conditioned (a filament, a corner of a few particles) the isotropic part only.
    const real trace = mxx + myy, det = mxx * myy - mxy * mxy;
    real ixx, ixy, iyy;
    if (det > 0.05 && trace > 0.6) {
      ixx = myy / det;
      ixy = -mxy / det;
      iyy = mxx / det;
    } else {
      ixx = iyy = 1 / std::max(0.5 * trace, real(0.25));
      ixy = 0;
    }
    // The inverse serves this particle's divergence, slopes and shift sums below; no later pass
    // reads it, so it is not stored.
    const real gux = horizontal_sum(acc.gux), guy = horizontal_sum(acc.guy);
    const real gvx = horizontal_sum(acc.gvx), gvy = horizontal_sum(acc.gvy);
    div[i] = ixx * gux + ixy * (guy + gvx) + iyy * gvy;
    if constexpr (Shifting) {
      const real cx = horizontal_sum(acc.cx), cy = horizontal_sum(acc.cy);
      shift_gx[i] = cx;
      shift_gy[i] = cy;
      // grad u = M (gux, guy), grad v = M (gvx, gvy), each dotted with grad C.
      shift_gu[i] = cx * (ixx * gux + ixy * guy) + cy * (ixy * gux + iyy * guy);
      shift_gv[i] = cx * (ixx * gvx + ixy * gvy) + cy * (ixy * gvx + iyy * gvy);
    }
    const real glx = horizontal_sum(acc.glx), gly = horizontal_sum(acc.gly);
    gx[i] = ixx * glx + ixy * gly;
    gy[i] = ixy * glx + iyy * gly;
    // Water left alone on a slope (a Shepard sum little above its own 1/3: no neighbourhood to
    // take a slope from) would coast up a dry bed for ever: it takes the bed's own slope
    // (central difference), as a thin film on a frictionless slope does, blended in as the
    // Shepard sum falls from 0.55 to 0.4, and only while it moves (a puddle at rest stays).
    real alone = 0;
    if (const Bed2D& bed = *regions_[region_of(i)].bed; !bed.is_flat()) {
      const real moving =
          std::min(planar_length(u[i], v[i]) / (std::max(c[i], real(1e-12)) * config_.rest_threshold), real(1));
      alone = std::clamp((real(0.55) - horizontal_sum(acc.shepard)) / real(0.15), real(0), real(1)) * moving * moving;
      if (alone > 0) {
        const real step = 0.1 * h[i];
        const real bx = (bed.elevation(x[i] + step, y[i]) - bed.elevation(x[i] - step, y[i])) / (2 * step);
        const real by = (bed.elevation(x[i], y[i] + step) - bed.elevation(x[i], y[i] - step)) / (2 * step);
        gx[i] += alone * (bx - gx[i]);
        gy[i] += alone * (by - gy[i]);
      }
    }
    // The pair-mean moments A = -sum V_j F_ij(h_ij) r (x) r: a full lattice support has A = lbar I.
    // Bounded tighter than M (as in 1D): at an edge a large pair factor would over-weight the few
    // neighbours present. The scalar 1 / lbar (walls) from half the trace; the matrix kept for the
    // rates pass with its eigenvalues lbar +- spread, the spread bounded by the trusted anisotropy
    // (Solver2DConfig::regulariser_anisotropy) and each eigenvalue as the scalar:
    // A_b = l2 I + (l1 - l2) (A - lambda2 I) / (lambda1 - lambda2), the spectral projector of A
    // (stable as the spread closes: l1 - l2 shrinks with it).
    const real axx = horizontal_sum(acc.axx), axy = horizontal_sum(acc.axy), ayy = horizontal_sum(acc.ayy);
    const real lbar = 0.5 * (axx + ayy);
    inv_lbar[i] = 1 / std::clamp(lbar, real(0.8), real(1.25));
    // Rest switch and edges, as in the 1D model (swe1d/reach_model.cpp).
    const real d_i = std::max(d[i], real(1e-12));
    const real speed = planar_length(u[i], v[i]);
    real departure = std::max(speed / std::max(c[i], real(1e-12)), h[i] * planar_length(gx[i], gy[i]) / d_i);
    const real ex = horizontal_sum(acc.ex), ey = horizontal_sum(acc.ey);
    const real edge = planar_length(ex, ey) * h[i];  // about 0.74 at a straight edge (Wendland C2, 2D)
    const real shepard = horizontal_sum(acc.shepard);
    const real edge_side = std::clamp((edge - real(0.05)) / real(0.3), real(0), real(1));
    one_sided[i] = std::max(std::clamp((real(0.9) - shepard) / real(0.3), real(0), real(1)),
                            shepard < real(0.97) ? edge_side : real(0));
    {
      const real spread = std::sqrt(0.25 * (axx - ayy) * (axx - ayy) + axy * axy);
      // Only a full support's anisotropy is the arrangement's: at an edge of the water it is the
      // missing half, which the edge measures handle (one_sided, shore).
      const real trusted = std::min(spread, 0.5 * config_.regulariser_anisotropy * lbar) * (1 - one_sided[i]);
      const real l1 = std::clamp(lbar + trusted, real(0.8), real(1.25));
      const real l2 = std::clamp(lbar - trusted, real(0.8), real(1.25));
      const real t = spread > 1e-12 ? (l1 - l2) / (2 * spread) : real(0), lambda2 = lbar - spread;
      Axx[i] = l2 + t * (axx - lambda2);
      Axy[i] = t * axy;
      Ayy[i] = l2 + t * (ayy - lambda2);
    }

    real regulariser = 1;
    if (config_.hybrid_pressure && edge_side > 0) {
      // A kernel support beyond the edge. If the bed there rises above the level the edge is a
      // shore, held by the bed: regulariser off. If it lies below, an open front, which must
      // move even from rest. Either needs a void (Shepard sum about 1/2) where the support
      // reaches a wall: there the dummy particles fill 85% of it or more, only not symmetrically
      // (corners, the lattice against a curved wall), and that water is neither.
      const real norm = planar_length(ex, ey);
      const real ahead_x = x[i] - 2 * h[i] * ex / norm, ahead_y = y[i] - 2 * h[i] * ey / norm;
      const RegionSetup& setup = regions_[region_of(i)];
      const real void_fraction = std::clamp((real(0.85) - shepard) / real(0.2), real(0), real(1));
      if (setup.domain->contains({ahead_x, ahead_y})) {
        const real open = std::clamp((level[i] - setup.bed->elevation(ahead_x, ahead_y)) / d_i, real(0), real(1));
        departure = std::max(departure, edge_side * void_fraction * open);
        regulariser = 1 - edge_side * (1 - open);
      } else if (const std::size_t w = setup.domain->nearest_wall({x[i], y[i]}).wall;
                 !(w < setup.walls.size() && setup.walls[w].kind == WallKind::repellent)) {
        regulariser = 1 - edge_side * void_fraction;
      }  // else a repellent wall: its force stands for the void's missing pressure (pass_repellent_walls)
    }
    // Water alone on a slope takes its own (bed) slope, as a shore does.
    regulariser = std::min(regulariser, 1 - alone);
    shore[i] = 1 - regulariser;
    if constexpr (Shifting) {
      // Not at an edge of the water or a shore, nor within a kernel support of a shore: there
      // the kernel sum falls outwards and the shift crowds the shore, whose bed holds the water
      // (a film so squeezed at a shore of Thacker's bowl ran away: NaN at t = 2.3 s). Not across
      // a bore: where the surface changes by more than shift_steepness of the depth over h, a
      // first-order move would carry the depth across the jump.
      const real steepness = h[i] * planar_length(gx[i], gy[i]) / d_i;
      const real smooth = std::clamp(1 - steepness / shift_steepness, real(0), real(1));
      const real edges = std::max({one_sided[i], shore[i], horizontal_max(edge_zone)});
      shift_weight[i] = (1 - edges) * smooth;
    }
    // Quadratic in the departure, so round-off at rest stays round-off (see 1D).
    const real ratio = std::min(departure / config_.rest_threshold, real(1));
    // On a sloping bed a shore keeps 0.3 of the regulariser while the water moves: with none,
    // nothing keeps the shore zone's particles apart (the shore force is a difference form)
    // and they pair up (cases/thacker_2d/README.md); at rest it is off all the same.
    const real kept = regions_[region_of(i)].bed->is_flat() ? regulariser : std::max(regulariser, real(0.3));
    phi[i] = config_.hybrid_pressure ? ratio * ratio * kept : real(1);
    if constexpr (Consistent != Consistency::off) {
      // The depth's consistency with the arrangement (header): inside moving water only, so a
      // lake at rest stays exactly at rest and an edge (no closed cells) is left alone.
      const real cells = horizontal_sum(fill.cell);
      fill_error[i] = cells > 0 ? (1 - one_sided[i]) * (1 - shore[i]) * ratio * ratio * (horizontal_sum(fill.area) / cells - 1) : 0;
    }
  });
}

real RegionModel::power_cell_area(std::size_t i, std::span<CellGenerator> generators) const {
  const real *x = store_.data(f_.x), *y = store_.data(f_.y), *V = store_.data(f_.V), *h = store_.data(f_.h);
  geometry::PowerCell cell(Kernel::support * h[i]);
  // The nearest wall closes the cell along its line (dummy particles, laid at the initial
  // spacing, would cut a stretched particle's cell short of the wall).
  // An open edge has water beyond it (the buffers, which are not generators): a cell there is
  // left open.
  const std::size_t r = region_of(i);
  const geometry::Domain::WallHit wall = regions_[r].domain->nearest_wall({x[i], y[i]});
  if (wall.distance < Kernel::support * h[i]) {
    if (wall.wall == 0 && is_open_edge(r, wall.edge)) return 0;
    cell.cut_by_wall(wall.point[0] - x[i], wall.point[1] - y[i], wall.normal[0], wall.normal[1]);
  }
  // The nearest twelve first, in order: they cut the cell down to about its size, so most of
  // the others (in any order) only compare.
  const auto by_distance = [](const CellGenerator& a, const CellGenerator& b) { return a.r2 < b.r2; };
  const auto nearest = generators.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(12, generators.size()));
  std::nth_element(generators.begin(), nearest, generators.end(), by_distance);
  std::sort(generators.begin(), nearest, by_distance);
  const real w_i = V[i] / std::numbers::pi;
  for (const auto& [r2, j] : generators) {
    cell.cut_by_neighbour(x[j] - x[i], y[j] - y[i], w_i, V[j] / std::numbers::pi);
    if (cell.empty()) return 0;
  }
  return cell.closed() ? cell.area() : 0;
}

namespace {

/// Manning's friction factor g n^2 |U| / d^(4/3) (the semi-implicit drag's rate), zero on a
/// frictionless bed.
inline real_batch manning_rate(const real_batch& g, const real_batch& n, const real_batch& u, const real_batch& v,
                               const real_batch& d) noexcept {
  const real_batch rate = g * n * n * xsimd::sqrt(u * u + v * v) / xsimd::pow(d, real_batch(4.0 / 3.0));
  return select(n == real_batch(0), real_batch(0), rate);
}

}  // namespace

void RegionModel::set_eddy_viscosity() {
  // nu_t d for every particle that is some fluid particle's neighbour (fluid, buffers, dummy and
  // mirror particles: their depth and mirrored velocity are set), from its own state. A batch at
  // a time (the depth's power, scalar, was most of this loop); lanes past the store are not
  // written, padding keeps nu_t d = 0.
  using T = real_batch;
  const T sqrt_g(std::sqrt(config_.gravity)), nu(config_.eddy_viscosity), elder(config_.elder_coefficient);
  const std::size_t n = store_.size();
  const real *d = store_.data(f_.d), *u = store_.data(f_.u), *v = store_.data(f_.v);
  real* nud = store_.data(f_.nud);
  parallel_for_batches(n, [&](std::size_t i) {
    const std::size_t lanes = std::min(simd_width, n - i);
    alignas(64) real manning[simd_width] = {};
    for (std::size_t l = 0; l < lanes; ++l) manning[l] = regions_[region_of(i + l)].manning;
    const T depth = xsimd::max(T::load_aligned(d + i), T(0)), us = T::load_aligned(u + i), vs = T::load_aligned(v + i);
    const T shear_velocity = sqrt_g * T::load_aligned(manning) * xsimd::sqrt(us * us + vs * vs) /
                             xsimd::pow(xsimd::max(depth, T(1e-12)), T(1.0 / 6.0));
    alignas(64) real out[simd_width];
    ((nu + elder * shear_velocity * depth) * depth).store_aligned(out);
    std::copy_n(out, lanes, nud + i);
  });
}

template <class T, bool Turbulent>
void RegionModel::pass_rates() {
  const real *x = store_.data(f_.x), *y = store_.data(f_.y), *V = store_.data(f_.V), *h = store_.data(f_.h);
  const real *u = store_.data(f_.u), *v = store_.data(f_.v), *level = store_.data(f_.level), *d = store_.data(f_.d);
  const real *kind = store_.data(f_.kind), *region = store_.data(f_.region), *c = store_.data(f_.c);
  const real *zb = store_.data(f_.zb), *P = store_.data(f_.P), *phi = store_.data(f_.phi);
  const real *gx = store_.data(f_.gx), *gy = store_.data(f_.gy);
  const real *one_sided = store_.data(f_.one_sided), *shore = store_.data(f_.shore);
  const real *div = store_.data(f_.div), *fill_error = store_.data(f_.fill_error);
  real *dudt = store_.data(f_.dudt), *dvdt = store_.data(f_.dvdt), *dddt = store_.data(f_.dddt);
  const real *Axx = store_.data(f_.Axx), *Axy = store_.data(f_.Axy), *Ayy = store_.data(f_.Ayy);
  const real* nud = store_.data(f_.nud);
  const RateConstants k{config_.gravity, config_.alpha, config_.beta};
  parallel_for_particles(search_.grid(), [&](ParticleIndex i, std::span<const IndexRange> candidates) {
    if (kind[i] != fluid_kind) return;
    const ParticleI<T> pi{T(x[i]),     T(y[i]),     T(u[i]),  T(v[i]),        T(d[i]),  T(h[i]),
                          T(1 / h[i]), T(c[i]),     T(level[i]), T(zb[i]),    T(P[i]),  T(phi[i]),
                          T(gx[i]),    T(gy[i]),    T(one_sided[i]), T(shore[i]), T(region[i]),
                          T(Axx[i]), T(Axy[i]), T(Ayy[i]), T(nud[i])};
    RateSums<T> acc;
    for_each_candidate_within_2d<T>(candidates, x, y, h, x[i], y[i], h[i], Kernel::support, [&](std::size_t j, const auto& lanes) {
      rate_pair<Turbulent>(acc, pi, load_at<T>(x, j), load_at<T>(y, j), load_at<T>(V, j), load_at<T>(u, j),
                           load_at<T>(v, j), load_at<T>(d, j), load_at<T>(h, j), load_at<T>(c, j), load_at<T>(level, j),
                           load_at<T>(zb, j), load_at<T>(Axx, j), load_at<T>(Axy, j), load_at<T>(Ayy, j),
                           load_at<T>(gx, j), load_at<T>(gy, j), load_at<T>(one_sided, j), load_at<T>(shore, j),
                           load_at<T>(region, j), Turbulent ? load_at<T>(nud, j) : T(0), k, lanes);
    });
    // At a shore the regulariser is off and the level term is -g times i's renormalised surface
    // slope (full matrix), exact for a planar surface even one-sided (Bonet & Lok 1999), so the
    // edge moves with the water body. Elsewhere the pair form, antisymmetric between pairs.
    const real s = shore[i], g = k.g;
    dudt[i] = horizontal_sum(acc.ax) + horizontal_sum(acc.visc_x) - s * g * gx[i];
    dvdt[i] = horizontal_sum(acc.ay) + horizontal_sum(acc.visc_y) - s * g * gy[i];
    if constexpr (Turbulent) {
      dudt[i] += horizontal_sum(acc.turb_x);
      dvdt[i] += horizontal_sum(acc.turb_y);
    }
    const real zone = std::max(s, horizontal_max(acc.shore_zone));
    dddt[i] = -d[i] * div[i] + horizontal_sum(acc.diffusion) - zone * horizontal_sum(acc.diffusion_linear);
    // Near a shore on a sloping bed the diffusion's planar-surface corrections need not vanish
    // with the depth: there it may take at most half the depth per c / h (so never below the
    // Courant step), or a film is drained to nothing and the positivity step collapses.
    const real diffusion = horizontal_sum(acc.diffusion) - zone * horizontal_sum(acc.diffusion_linear);
    const real bound = 0.5 * d[i] * c[i] / h[i];
    if (zone > 0 && diffusion < -bound && !regions_[region_of(i)].bed->is_flat())
      dddt[i] = -d[i] * div[i] + diffusion + zone * (-bound - diffusion);
    // The depth's consistency with the arrangement (pass_kernel_moments; header).
    if (config_.depth_consistency > 0) dddt[i] += config_.depth_consistency * c[i] / h[i] * d[i] * fill_error[i];
  });
}

template <class T>
void RegionModel::summation_depth() {
  // d_i = sum_j m_j W(r_ij, h_i) with h_i = h_factor sqrt(m_i / d_i): Newton on h_i
  // (Rodriguez-Paz & Bonet 2005). Dummy particles take part with m = spacing^2 d. The sums
  // run over SIMD batches of candidates and skip the batches beyond every lane's support, as
  // the pair passes do (they were scalar over every candidate, five times a continuity step).
  const real *x = store_.data(f_.x), *y = store_.data(f_.y), *m = store_.data(f_.m);
  const real *kind = store_.data(f_.kind), *region = store_.data(f_.region);
  real *d = store_.data(f_.d), *h = store_.data(f_.h);
  const real h_limit = std::min(h_cap_, search_.h_limit());
  const real eta2 = config_.h_factor * config_.h_factor;
  const std::size_t n = store_.size();
  // sum_j m_j W(r_ij, h_i) over region i's particles, and (with_derivative) its d/dh_i.
  auto kernel_sums = [&](ParticleIndex i, std::span<const IndexRange> candidates, bool with_derivative) {
    T w(0), dw(0);
    const T xi(x[i]), yi(y[i]), inv_h(1 / h[i]), region_i(region[i]);
    for_each_candidate_within_2d<T>(candidates, x, y, h, x[i], y[i], h[i], Kernel::support,
                                      [&](std::size_t j, const auto& lanes) {
                                        const T rx = xi - load_at<T>(x, j), ry = yi - load_at<T>(y, j);
                                        const T r = xsimd::sqrt(rx * rx + ry * ry);
                                        const auto same = lanes && load_at<T>(region, j) == region_i;
                                        const T mj = load_at<T>(m, j);
                                        w += select(same, mj * Kernel::value(r, inv_h), T(0));
                                        if (with_derivative) dw += select(same, mj * Kernel::h_derivative(r, inv_h), T(0));
                                      });
    return std::pair<real, real>{horizontal_sum(w), horizontal_sum(dw)};
  };
  std::vector<std::uint8_t> converged(n, 0);
  for (int iteration = 0; iteration < config_.summation_iterations; ++iteration) {
    std::atomic<std::size_t> remaining{0};
    parallel_for_particles(search_.grid(), [&](ParticleIndex i, std::span<const IndexRange> candidates) {
      if (kind[i] != fluid_kind || converged[i]) return;
      const auto [w, dw] = kernel_sums(i, candidates, true);
      // f(h) = w(h) - eta^2 m / h^2; f'(h) = dw/dh + 2 eta^2 m / h^3.
      const real f = w - eta2 * m[i] / (h[i] * h[i]);
      const real df = dw + 2 * eta2 * m[i] / (h[i] * h[i] * h[i]);
      real h_new = std::clamp(h[i] - f / df, 0.5 * h[i], 2 * h[i]);
      bool capped = false;
      if (h_new >= h_limit) {
        h_new = h_limit;
        capped = true;
      }
      const bool done = std::abs(h_new - h[i]) <= config_.summation_tolerance * h[i] || capped;
      h[i] = h_new;
      if (done) converged[i] = 1;
      else remaining.fetch_add(1, std::memory_order_relaxed);
    });
    if (remaining.load() == 0) break;
  }
  // Depth by summation at the converged h (written after the loop: no particle reads a
  // neighbour's new depth during it).
  std::vector<real> depth(n, 0);
  parallel_for_particles(search_.grid(), [&](ParticleIndex i, std::span<const IndexRange> candidates) {
    if (kind[i] == fluid_kind) depth[i] = kernel_sums(i, candidates, false).first;
  });
  for (std::size_t i = 0; i < n; ++i)
    if (kind[i] == fluid_kind) d[i] = depth[i];
}

void RegionModel::compute_pair_passes() {
  // The depth's consistency: the fill error every pass, the cells every other step (a step makes
  // two pair passes; each pass reads the cells last found, carried since in proportion to each
  // particle's area). Cells taken as found instead lagged a breathing flow's volume changes:
  // Thacker's bowl at 0.01 m read 0.74 % of h0 with them every other step, 0.40 % every step,
  // 0.26 % every pass (0.43 % off); carried, 0.28 % every other step. 2D dam break
  // (dambreak_channel_2d, 2 threads): 10.9 s off, 15.1 / 12.5 s with the cells every step /
  // every other step.
  // (By summation the depth is the kernel sum's: nothing to relax.)
  // Each combination is its own instantiation, so what is off costs nothing in the pair loop.
  // The shift's sums only in the mid-step evaluation: the corrector's shift reads them, and the
  // end-of-step ones would be rewritten before anything read them.
  const auto moments = [this]<Consistency Consistent>() {
    const bool shifting = config_.shifting > 0 && shift_sums_due_;
    if (config_.simd) shifting ? pass_kernel_moments<real_batch, Consistent, true>() : pass_kernel_moments<real_batch, Consistent, false>();
    else shifting ? pass_kernel_moments<real, Consistent, true>() : pass_kernel_moments<real, Consistent, false>();
  };
  if (config_.depth_consistency > 0 && !config_.depth_by_summation) {
    const bool cells = pair_passes_++ % 4 == 0;
    if (cells) {
      moments.template operator()<Consistency::fill_and_cells>();
      std::copy_n(store_.data(f_.cell_next), store_.size(), store_.data(f_.cell));
    } else {
      moments.template operator()<Consistency::fill>();
    }
  } else {
    moments.template operator()<Consistency::off>();
  }
  if (has_mirror_) refresh_mirror_ghosts(true);
  if (config_.turbulent()) {
    set_eddy_viscosity();
    if (config_.simd) pass_rates<real_batch, true>();
    else pass_rates<real, true>();
  } else {
    if (config_.simd) pass_rates<real_batch, false>();
    else pass_rates<real, false>();
  }
  if (has_repellent_) pass_repellent_walls();
}

void RegionModel::compute_rates() {
  derive_for_rates();
  pair_rates();
}

void RegionModel::update_wall_state() {
  if (config_.simd) pass_wall_state<real_batch>();
  else pass_wall_state<real>();
  if (has_mirror_) refresh_mirror_ghosts(false);
}

void RegionModel::derive_for_rates() {
  derive_particle_state();
  if (!config_.depth_by_summation) return;
  // The summation depth is part of the state the coupler samples and the passes read; its sums
  // take in the dummies (their m from the wall state), so the walls come first here.
  update_wall_state();
  if (config_.simd) summation_depth<real_batch>();
  else summation_depth<real>();
  derive_particle_state();
  if (has_mirror_) refresh_mirror_ghosts(false);
}

void RegionModel::pair_rates() {
  if (!config_.depth_by_summation) update_wall_state();  // with the summation depth derive_for_rates did
  compute_pair_passes();
}

void RegionModel::initialise() {
  search_.request_resort();
  update_neighbours(0);
  if (!segments_.empty()) {
    derive_particle_state();
    update_open_boundaries(0);
    update_neighbours(0);
  }
  compute_rates();
}

void RegionModel::predict(real dt) {
  // A batch of particles at a time: the friction's power and the depth's exponential, scalar,
  // were most of the corrector's and the predictor's time (xsimd's pow is 6x faster a value and
  // within 2 ulp of std::pow).
  using T = real_batch;
  const std::size_t n = store_.size();
  const T half(0.5 * dt), g(config_.gravity);
  const bool continuity = !config_.depth_by_summation;
  real *x = store_.data(f_.x), *y = store_.data(f_.y), *u = store_.data(f_.u), *v = store_.data(f_.v);
  real *d = store_.data(f_.d), *x0 = store_.data(f_.x0), *y0 = store_.data(f_.y0), *u0 = store_.data(f_.u0);
  real *v0 = store_.data(f_.v0), *d0 = store_.data(f_.d0);
  const real *dudt = store_.data(f_.dudt), *dvdt = store_.data(f_.dvdt), *dddt = store_.data(f_.dddt);
  const real *n_manning = store_.data(f_.manning), *kind = store_.data(f_.kind);
  parallel_for_batches(n, [&](std::size_t i) {
    const T k = T::load_aligned(kind + i);
    const auto valid = lanes_before<T>(i, n);  // the lanes past the store are padding: not written
    const auto fluid = valid && k == T(fluid_kind), moving = fluid || (valid && k == T(buffer_kind));  // a buffer's state holds; it only moves
    const T xs = T::load_aligned(x + i), ys = T::load_aligned(y + i), us = T::load_aligned(u + i), vs = T::load_aligned(v + i);
    const T ds = T::load_aligned(d + i);
    select(moving, xs, T::load_aligned(x0 + i)).store_aligned(x0 + i);
    select(moving, ys, T::load_aligned(y0 + i)).store_aligned(y0 + i);
    select(fluid, us, T::load_aligned(u0 + i)).store_aligned(u0 + i);
    select(fluid, vs, T::load_aligned(v0 + i)).store_aligned(v0 + i);
    select(fluid, ds, T::load_aligned(d0 + i)).store_aligned(d0 + i);
    select(moving, xs + half * us, xs).store_aligned(x + i);
    select(moving, ys + half * vs, ys).store_aligned(y + i);
    const T friction = manning_rate(g, T::load_aligned(n_manning + i), us, vs, ds);
    select(fluid, (us + half * T::load_aligned(dudt + i)) / (1 + half * friction), us).store_aligned(u + i);
    select(fluid, (vs + half * T::load_aligned(dvdt + i)) / (1 + half * friction), vs).store_aligned(v + i);
    if (continuity) select(fluid, ds * xsimd::exp(half * T::load_aligned(dddt + i) / ds), ds).store_aligned(d + i);
  });
  reflect_at_walls();
  shift_sums_due_ = true;
}

void RegionModel::correct(real dt) {
  using T = real_batch;
  const std::size_t n = store_.size();
  const T step(dt), g(config_.gravity), ln2(std::numbers::ln2);
  const bool continuity = !config_.depth_by_summation;
  real *x = store_.data(f_.x), *y = store_.data(f_.y), *u = store_.data(f_.u), *v = store_.data(f_.v);
  real* d = store_.data(f_.d);
  const real *x0 = store_.data(f_.x0), *y0 = store_.data(f_.y0), *u0 = store_.data(f_.u0), *v0 = store_.data(f_.v0);
  const real* d0 = store_.data(f_.d0);
  const real *dudt = store_.data(f_.dudt), *dvdt = store_.data(f_.dvdt), *dddt = store_.data(f_.dddt);
  const real *n_manning = store_.data(f_.manning), *kind = store_.data(f_.kind);
  parallel_for_batches(n, [&](std::size_t i) {
    const T k = T::load_aligned(kind + i);
    const auto valid = lanes_before<T>(i, n);
    const auto fluid = valid && k == T(fluid_kind), buffer = valid && k == T(buffer_kind);
    const T xs = T::load_aligned(x + i), ys = T::load_aligned(y + i), us = T::load_aligned(u + i), vs = T::load_aligned(v + i);
    const T ds = T::load_aligned(d + i), xs0 = T::load_aligned(x0 + i), ys0 = T::load_aligned(y0 + i);
    const T us0 = T::load_aligned(u0 + i), vs0 = T::load_aligned(v0 + i);
    // Friction with the mid-step speed and depth; position Verlet drift (as in 1D).
    const T friction = manning_rate(g, T::load_aligned(n_manning + i), us, vs, ds);
    const T u_new = (us0 + step * T::load_aligned(dudt + i)) / (1 + step * friction);
    const T v_new = (vs0 + step * T::load_aligned(dvdt + i)) / (1 + step * friction);
    select(fluid, u_new, us).store_aligned(u + i);
    select(fluid, v_new, vs).store_aligned(v + i);
    select(fluid, xs0 + T(0.5) * step * (us0 + u_new), select(buffer, xs0 + step * us, xs)).store_aligned(x + i);
    select(fluid, ys0 + T(0.5) * step * (vs0 + v_new), select(buffer, ys0 + step * vs, ys)).store_aligned(y + i);
    // The step was sized so the depth shrinks by at most half at the start-of-step rate
    // (stable_dt); the mid-step rate of a thin particle among scattering neighbours can be
    // many times that, and the exponential would take it to nothing in one step (then its
    // volume m / d explodes and splitting cascades: cases/isolated_building/README.md). Hold
    // it to the same half; the next step is sized on the new rate. Growth is held to twofold
    // a step, but the step is not sized for it: a film split off against a wall, squeezed
    // between the oncoming water and the dummies' mirrored velocity, grew to 3e21 m and
    // collapsed the step (isolated_building); sizing the step on growth as well resolves such a
    // runaway instead of checking it (Thacker at 0.01 m then blew up to 3e12 m).
    if (continuity) {
      const T growth = xsimd::exp(xsimd::clip(step * T::load_aligned(dddt + i) / ds, -ln2, ln2));
      select(fluid, T::load_aligned(d0 + i) * growth, ds).store_aligned(d + i);
    }
  });
  if (config_.shifting > 0) shift_particles(dt);
  shift_sums_due_ = false;
  reflect_at_walls();
}

void RegionModel::shift_particles(real dt) {
  // Fickian particle shifting (Lind et al. 2012, J. Comput. Phys. 231:1499) with the
  // coefficient A h |U| dt (Skillen et al. 2013, Comput. Methods Appl. Mech. Eng. 265:163):
  // dr_i = -A h_i |U_i| dt grad C_i, C = sum_j V_j W_ij, so a lattice that the flow has
  // compressed or stretched unevenly relaxes as the water moves (a lake at rest: no shift).
  // Depth and velocity move with the particle to first order (the level by its renormalised
  // slope, the bed exactly); the volume m is untouched, so the ledger is as it was. Where it
  // acts: shift_weight (pass_kernel_moments).
  const std::size_t n = store_.size();
  const real A = config_.shifting;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 2048), [&](const tbb::blocked_range<std::size_t>& range) {
    real *x = store_.data(f_.x), *y = store_.data(f_.y), *u = store_.data(f_.u), *v = store_.data(f_.v), *d = store_.data(f_.d);
    const real *h = store_.data(f_.h), *kind = store_.data(f_.kind), *zb = store_.data(f_.zb);
    const real *gx = store_.data(f_.gx), *gy = store_.data(f_.gy), *weight = store_.data(f_.shift_weight);
    const real *shift_gx = store_.data(f_.shift_gx), *shift_gy = store_.data(f_.shift_gy);
    const real *shift_gu = store_.data(f_.shift_gu), *shift_gv = store_.data(f_.shift_gv);
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      if (kind[i] != fluid_kind) continue;
      // dr = -scale grad C, at most a tenth of h in one step.
      real scale = A * h[i] * planar_length(u[i], v[i]) * dt * weight[i];
      const real gradient = planar_length(shift_gx[i], shift_gy[i]);
      if (!(scale * gradient > 0)) continue;
      scale = std::min(scale, real(0.1) * h[i] / gradient);
      const real sx = -scale * shift_gx[i], sy = -scale * shift_gy[i];
      const Bed2D& bed = *regions_[region_of(i)].bed;
      const real level = zb[i] + d[i] + sx * gx[i] + sy * gy[i];
      const real zb_new = bed.is_flat() ? zb[i] : bed.elevation(x[i] + sx, y[i] + sy);
      if (!(level - zb_new > real(0.5) * d[i])) continue;  // the move would drain the particle: none
      x[i] += sx;
      y[i] += sy;
      d[i] = level - zb_new;
      u[i] -= scale * shift_gu[i];
      v[i] -= scale * shift_gv[i];
    }
  });
}

void RegionModel::reflect_at_walls() {
  // A fluid particle that crossed a wall is mirrored back across it with its normal velocity
  // reversed (elastic), so no volume leaves a closed region.
  const std::size_t n = store_.size();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 2048), [&](const tbb::blocked_range<std::size_t>& range) {
    real *x = store_.data(f_.x), *y = store_.data(f_.y), *u = store_.data(f_.u), *v = store_.data(f_.v);
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      if (is_wall(i)) continue;
      const geometry::Domain& domain = *regions_[region_of(i)].domain;
      if (domain.contains({x[i], y[i]})) continue;
      if (crossed_open_edge(region_of(i), {x[i], y[i]})) continue;  // leaves: becomes buffer
      const auto hit = domain.nearest_wall({x[i], y[i]});
      x[i] = 2 * hit.point[0] - x[i];
      y[i] = 2 * hit.point[1] - y[i];
      const real un = u[i] * hit.normal[0] + v[i] * hit.normal[1];
      if (un < 0) {
        u[i] -= 2 * un * hit.normal[0];
        v[i] -= 2 * un * hit.normal[1];
      }
    }
  });
}

StageSpec RegionModel::stage(sim::StepPhase phase, const sim::StepContext& context) {
  sim::StepBodies bodies;
  bodies.neighbours = [this](const sim::StepContext& step) {
    update_open_boundaries(step.time);
    real umax = 0;
    const real *u = store_.data(f_.u), *v = store_.data(f_.v);
    for (std::size_t i = 0; i < store_.size(); ++i) umax = std::max(umax, planar_length(u[i], v[i]));
    update_neighbours(1.5 * umax * step.dt);
  };
  bodies.predict = [this](const sim::StepContext& step) { predict(step.dt); };
  bodies.derive = [this](const sim::StepContext&) { derive_for_rates(); };
  bodies.rates = [this](const sim::StepContext&) { pair_rates(); };
  bodies.correct = [this](const sim::StepContext& step) { correct(step.dt); };
  return sim::model_stage(key(), phase, context, bodies);
}

void RegionModel::step(real dt) {
  sim::run_step(*this, step_time_, dt);
  step_time_ += dt;
}

std::size_t RegionModel::count_pairs() const {
  const real *x = store_.data(f_.x), *y = store_.data(f_.y), *h = store_.data(f_.h), *kind = store_.data(f_.kind);
  std::atomic<std::size_t> total{0};
  parallel_for_particles(search_.grid(), [&](ParticleIndex i, std::span<const IndexRange> candidates) {
    if (kind[i] != fluid_kind) return;
    std::size_t local = 0;
    for_each_candidate<real>(candidates, [&](std::size_t j, bool) {
      const real support = h[i] + h[j];  // 2 h_ij
      const real dx = x[i] - x[j], dy = y[i] - y[j];
      if (dx * dx + dy * dy < support * support) ++local;
    });
    total.fetch_add(local, std::memory_order_relaxed);
  });
  return total.load();
}

real RegionModel::stable_dt(real cfl) const {
  const std::size_t n = store_.size();
  const real *h = store_.data(f_.h), *u = store_.data(f_.u), *v = store_.data(f_.v), *c = store_.data(f_.c);
  const real *d = store_.data(f_.d), *dddt = store_.data(f_.dddt), *kind = store_.data(f_.kind);
  const real *wall_a = store_.data(f_.wall_a), *nud = store_.data(f_.nud);
  const bool turbulent = config_.turbulent();  // nud is 0 (never written) without the closure
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 4096), std::numeric_limits<real>::infinity(),
      [&](const tbb::blocked_range<std::size_t>& range, real dt) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          // Buffer particles bring the boundary's speed to the water next to them: they count too.
          if (kind[i] == buffer_kind) dt = std::min(dt, cfl * h[i] / (planar_length(u[i], v[i]) + c[i] + 1e-300));
          if (kind[i] != fluid_kind) continue;
          dt = std::min(dt, cfl * h[i] / (planar_length(u[i], v[i]) + c[i] + 1e-300));
          // Positivity (Chang, Chang & Garcia 2021): depth may shrink by at most half in a step.
          if (dddt[i] < 0) dt = std::min(dt, 0.5 * d[i] / -dddt[i]);
          // The turbulence closure's diffusion: dt <= 0.125 h^2 / nu (Morris et al. 1997).
          if (turbulent && nud[i] > 0) dt = std::min(dt, 0.125 * h[i] * h[i] * d[i] / nud[i]);
          // Repellent walls are stiff: the force condition dt <= 0.25 sqrt(h / |a|) (Monaghan 1992).
          if (wall_a[i] > 0) dt = std::min(dt, 0.25 * std::sqrt(h[i] / wall_a[i]));
        }
        return dt;
      },
      [](real a, real b) { return std::min(a, b); });
}

std::string RegionModel::describe_limiting_particle(real cfl) const {
  const std::size_t n = store_.size();
  real best = std::numeric_limits<real>::infinity();
  std::size_t arg = n;
  const real *h = store_.data(f_.h), *u = store_.data(f_.u), *v = store_.data(f_.v), *c = store_.data(f_.c);
  const real *d = store_.data(f_.d), *dddt = store_.data(f_.dddt);
  for (std::size_t i = 0; i < n; ++i) {
    if (is_wall(i)) continue;
    real dt = cfl * h[i] / (planar_length(u[i], v[i]) + c[i] + 1e-300);
    if (dddt[i] < 0) dt = std::min(dt, 0.5 * d[i] / -dddt[i]);
    if (dt < best) {
      best = dt;
      arg = i;
    }
  }
  if (arg == n) return "no 2D particles";
  std::ostringstream out;
  out << "2D particle id " << store_.ids()[arg] << " (region '" << regions_[region_of(arg)].name
      << "', x = " << store_.data(f_.x)[arg] << " m, y = " << store_.data(f_.y)[arg] << " m; d = " << d[arg]
      << " m, u = " << u[arg] << " m/s, v = " << v[arg] << " m/s, h = " << h[arg] << " m) limits dt to " << best
      << " s";
  return out.str();
}

void RegionModel::check_health(real time) const {
  const std::size_t n = store_.size();
  const real *x = store_.data(f_.x), *y = store_.data(f_.y), *u = store_.data(f_.u), *v = store_.data(f_.v);
  const real* d = store_.data(f_.d);
  for (std::size_t i = 0; i < n; ++i) {
    if (is_wall(i)) continue;
    const bool finite = std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(u[i]) && std::isfinite(v[i]) &&
                        std::isfinite(d[i]);
    if (finite && d[i] > 0) continue;
    std::ostringstream out;
    out << "numerical failure at t = " << time << " s: 2D particle id " << store_.ids()[i] << " in region '"
        << regions_[region_of(i)].name << "' at x = " << x[i] << " m, y = " << y[i] << " m has "
        << (finite ? "a non-positive depth" : "a non-finite state") << ": d = " << d[i] << " m, u = " << u[i]
        << " m/s, v = " << v[i] << " m/s";
    throw NumericalFailure(out.str());
  }
}

void RegionModel::refresh_output_fields() {
  const std::size_t n = store_.size();
  const real *u = store_.data(f_.u), *v = store_.data(f_.v);
  real* speed = store_.data(f_.speed);
  for (std::size_t i = 0; i < n; ++i) speed[i] = planar_length(u[i], v[i]);
}

real RegionModel::stored_volume() const {
  real total = 0;
  const real *m = store_.data(f_.m), *kind = store_.data(f_.kind);
  for (std::size_t i = 0; i < store_.size(); ++i)
    if (kind[i] == fluid_kind) total += m[i];
  // Received at an interface and not yet entered (less than one particle per column).
  for (const OpenSegment& seg : segments_)
    if (seg.condition->is_interface()) total += seg.port.pending();
  return total;
}

const RegionModel::OpenSegment* RegionModel::find_interface(const std::string& name) const noexcept {
  for (const OpenSegment& seg : segments_)
    if (seg.condition->is_interface() && seg.condition->name == name) return &seg;
  return nullptr;
}

couple::Port* RegionModel::interface_port(const std::string& name) {
  const OpenSegment* seg = find_interface(name);
  return seg ? &segments_[static_cast<std::size_t>(seg - segments_.data())].port : nullptr;
}

std::vector<couple::PortState> RegionModel::sample_inside(const std::string& name, std::span<const real> inside) const {
  const OpenSegment* seg = find_interface(name);
  if (!seg) throw std::logic_error("2D model: no interface named '" + name + "'");
  // Across the edge at the column middles: depth and discharge integrated over the width;
  // the buffers count (they hold the other model's water in the overlap). A column's stations
  // are sampled together (sample_fluid_points).
  const std::size_t stations = inside.size();
  std::vector<FluidSample> samples(seg->columns * stations);
  std::vector<real> px(stations), py(stations);
  for (std::size_t c = 0; c < seg->columns; ++c) {
    const real a = (static_cast<real>(c) + 0.5) * seg->column_width;
    for (std::size_t k = 0; k < stations; ++k) {
      px[k] = seg->start[0] + a * seg->tangent[0] - inside[k] * seg->outward[0];
      py[k] = seg->start[1] + a * seg->tangent[1] - inside[k] * seg->outward[1];
    }
    sample_fluid_points(seg->region, px, py, true, std::span<FluidSample>(samples).subspan(c * stations, stations));
  }
  std::vector<couple::PortState> out;
  out.reserve(stations);
  for (std::size_t k = 0; k < stations; ++k) {
    couple::PortState p;
    real q = 0, wet_width = 0, level = 0;
    for (std::size_t c = 0; c < seg->columns; ++c) {
      const FluidSample& f = samples[c * stations + k];
      if (f.weight < 0.3) continue;  // dry, as sample()
      p.area += f.d * seg->column_width;
      q += f.d * (f.u * seg->outward[0] + f.v * seg->outward[1]) * seg->column_width;
      level += f.level * seg->column_width;
      wet_width += seg->column_width;
    }
    if (wet_width > 0) p.level = level / wet_width;
    if (p.area > 0) p.outward_velocity = q / p.area;
    out.push_back(p);
  }
  return out;
}

sim::ProbeColumns RegionModel::probe_columns() const {
  return {{"d", "level", "u", "v", "speed", "zb"}, {"m", "m", "m/s", "m/s", "m/s", "m"}};
}

RegionModel::FluidSample RegionModel::sample_fluid(std::size_t r, real px, real py, bool with_buffer) const {
  FluidSample out;
  sample_fluid_points(r, std::span<const real>(&px, 1), std::span<const real>(&py, 1), with_buffer,
                      std::span<FluidSample>(&out, 1));
  return out;
}

void RegionModel::sample_fluid_points(std::size_t r, std::span<const real> px, std::span<const real> py, bool with_buffer,
                                      std::span<FluidSample> out) const {
  // Normalised kernel sums (Shepard) over the water of region r, a batch of points at once, the
  // points as the lanes: the coupler's stations and a segment's interior samples lie a spacing
  // or so apart, so one point's candidates are most of its neighbours' too. Each candidate in
  // the cells within reach of the batch is loaded once and weighed for every point (beyond its
  // support the kernel is exactly zero). The cells within reach: a particle with weight at a
  // point lies within the largest support (support x h_limit) and has moved at most
  // cell / 2 - h_limit since it was binned (NeighbourSearch's bound).
  using T = real_batch;
  for (FluidSample& f : out) f = {};
  if (store_.size() == 0) return;
  const CellGrid& grid = search_.grid();
  const real h_limit = search_.h_limit();
  const real reach = Kernel::support * h_limit + std::max(grid.cell_size() / 2 - h_limit, real(0));
  const real *x = store_.data(f_.x), *y = store_.data(f_.y), *V = store_.data(f_.V), *h = store_.data(f_.h);
  const real *d = store_.data(f_.d), *level = store_.data(f_.level), *u = store_.data(f_.u), *v = store_.data(f_.v);
  const real *kind = store_.data(f_.kind), *region = store_.data(f_.region);
  const real also_water = with_buffer ? buffer_kind : fluid_kind;
  for (std::size_t first = 0; first < px.size(); first += simd_width) {
    const std::size_t lanes = std::min(simd_width, px.size() - first);
    alignas(64) real lx[simd_width], ly[simd_width];
    real x_lo = px[first], x_hi = px[first], y_lo = py[first], y_hi = py[first];
    for (std::size_t l = 0; l < simd_width; ++l) {
      const std::size_t k = first + std::min(l, lanes - 1);  // spare lanes repeat the last point
      lx[l] = px[k];
      ly[l] = py[k];
      x_lo = std::min(x_lo, px[k]);
      x_hi = std::max(x_hi, px[k]);
      y_lo = std::min(y_lo, py[k]);
      y_hi = std::max(y_hi, py[k]);
    }
    const T px_b = T::load_aligned(lx), py_b = T::load_aligned(ly);
    T weight(0), sd(0), slevel(0), su(0), sv(0), h_max(0);
    std::int64_t cx_lo, cy_lo, cx_hi, cy_hi;
    grid.cell_coordinates(x_lo - reach, y_lo - reach, cx_lo, cy_lo);
    grid.cell_coordinates(x_hi + reach, y_hi + reach, cx_hi, cy_hi);
    for (std::int64_t cy = cy_lo; cy <= cy_hi; ++cy)
      for (std::int64_t cx = cx_lo; cx <= cx_hi; ++cx) {
        const std::uint64_t key = grid.key_of_cell(cx, cy);
        if (key == ~std::uint64_t{0}) continue;
        const std::size_t cell = grid.find_cell(key);
        if (cell >= grid.cell_count()) continue;
        const IndexRange range = grid.cell(cell);
        for (ParticleIndex j = range.begin; j < range.end; ++j) {
          if ((kind[j] != fluid_kind && kind[j] != also_water) || region[j] != static_cast<real>(r)) continue;
          const T rx = px_b - T(x[j]), ry = py_b - T(y[j]);
          const T w = T(V[j]) * Kernel::value(xsimd::sqrt(rx * rx + ry * ry), T(1 / h[j]));
          h_max = xsimd::select(w > T(0), xsimd::max(h_max, T(h[j])), h_max);
          weight += w;
          sd += w * T(d[j]);
          slevel += w * T(level[j]);
          su += w * T(u[j]);
          sv += w * T(v[j]);
        }
      }
    alignas(64) real lanes_w[simd_width], lanes_d[simd_width], lanes_level[simd_width], lanes_u[simd_width],
        lanes_v[simd_width], lanes_h[simd_width];
    weight.store_aligned(lanes_w);
    sd.store_aligned(lanes_d);
    slevel.store_aligned(lanes_level);
    su.store_aligned(lanes_u);
    sv.store_aligned(lanes_v);
    h_max.store_aligned(lanes_h);
    for (std::size_t l = 0; l < lanes; ++l) {
      FluidSample& f = out[first + l];
      f.weight = lanes_w[l];
      f.h_max = lanes_h[l];
      if (f.weight > 0) {
        f.d = lanes_d[l] / f.weight;
        f.level = lanes_level[l] / f.weight;
        f.u = lanes_u[l] / f.weight;
        f.v = lanes_v[l] / f.weight;
      }
    }
  }
}

std::vector<real> RegionModel::sample(const sim::ProbePoint& point) const {
  const std::size_t r = region_index(point.reach);
  const real zb = regions_[r].bed->elevation(point.x, point.y);
  const FluidSample f = sample_fluid(r, point.x, point.y);
  // Below a third of a full neighbourhood the point counts as dry (beyond a shoreline).
  if (f.weight < 0.3) return {0, zb, 0, 0, 0, zb};
  return {f.d, f.level, f.u, f.v, planar_length(f.u, f.v), zb};
}

// ---------------------------------------------------------------------------------------
// Open boundaries (header).

void RegionModel::place_open_boundary_walls(std::size_t r) {
  const RegionSetup& setup = regions_[r];
  const geometry::Outline& outer = setup.domain->outer();
  const std::size_t edges = outer.edges().size();
  const real dx = setup.spacing;
  // Long enough for any buffer strip: two capped smoothing lengths and two spacings.
  const real extension = 2 * h_cap_ + 2 * dx;
  for (const OpenSegment& seg : segments_) {
    if (seg.region != r) continue;
    for (bool at_start : {true, false}) {
      // The wall meeting the open edge at this vertex, continued straight beyond the vertex.
      const std::size_t neighbour = at_start ? (seg.edge + edges - 1) % edges : (seg.edge + 1) % edges;
      const geometry::Edge& wall = outer.edges()[neighbour];
      if (is_open_edge(r, neighbour)) continue;  // two open edges meet: no wall between them
      const geometry::Point vertex = at_start ? seg.start
                                              : geometry::Point{seg.start[0] + seg.length * seg.tangent[0],
                                                                seg.start[1] + seg.length * seg.tangent[1]};
      geometry::Point ahead = wall.tangent(at_start ? 1 : 0);
      if (!at_start) ahead = {-ahead[0], -ahead[1]};
      if (ahead[0] * seg.outward[0] + ahead[1] * seg.outward[1] < 0.1) continue;  // the wall folds back inside
      // The wall's water side: towards the strip (along +tangent from the start, -tangent from the end).
      geometry::Point water{-ahead[1], ahead[0]};
      const real towards = (water[0] * seg.tangent[0] + water[1] * seg.tangent[1]) * (at_start ? 1 : -1);
      if (towards < 0) water = {-water[0], -water[1]};
      const auto count = static_cast<std::size_t>(std::ceil(extension / dx));
      const std::size_t first = store_.append(count * static_cast<std::size_t>(setup.wall_layers));
      std::size_t i = first;
      for (std::size_t j = 0; j < count; ++j)
        for (int layer = 0; layer < setup.wall_layers; ++layer, ++i) {
          const real along = (static_cast<real>(j) + 0.5) * dx, out = (layer + 0.5) * dx;
          const real px = vertex[0] + along * ahead[0] - out * water[0];
          const real py = vertex[1] + along * ahead[1] - out * water[1];
          store_.data(f_.x)[i] = px;
          store_.data(f_.y)[i] = py;
          store_.data(f_.V)[i] = dx * dx;
          store_.data(f_.h)[i] = config_.h_factor * dx;
          store_.data(f_.d)[i] = 0;
          store_.data(f_.m)[i] = 0;
          store_.data(f_.zb)[i] = setup.bed->elevation(px, py);
          store_.data(f_.level)[i] = store_.data(f_.zb)[i];
          store_.data(f_.kind)[i] = wall_kind;
          store_.data(f_.region)[i] = static_cast<real>(r);
          store_.data(f_.nx)[i] = water[0];
          store_.data(f_.ny)[i] = water[1];
          store_.data(f_.no_slip)[i] = !setup.walls.empty() && setup.walls[0].no_slip ? 1 : 0;
          set_lattice_moments(i);
        }
    }
  }
}

int RegionModel::segment_at(std::size_t region, geometry::Point p, real& along, real& beyond) const noexcept {
  int best = -1;
  real best_beyond = std::numeric_limits<real>::infinity();
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    const OpenSegment& seg = segments_[k];
    if (seg.region != region) continue;
    const real qx = p[0] - seg.start[0], qy = p[1] - seg.start[1];
    const real a = qx * seg.tangent[0] + qy * seg.tangent[1], b = qx * seg.outward[0] + qy * seg.outward[1];
    // Half a column of slack past the ends: water leaving through a corner is still leaving.
    const real slack = 0.5 * seg.column_width;
    if (b > 0 && a >= -slack && a <= seg.length + slack && b < best_beyond) {
      best = static_cast<int>(k);
      best_beyond = b;
      along = std::clamp(a, real(0), seg.length);
      beyond = b;
    }
  }
  return best;
}

bool RegionModel::is_open_edge(std::size_t region, std::size_t edge) const noexcept {
  return std::any_of(segments_.begin(), segments_.end(),
                     [&](const OpenSegment& o) { return o.region == region && o.edge == edge; });
}

bool RegionModel::crossed_open_edge(std::size_t region, geometry::Point p) const noexcept {
  real along, beyond;
  return segment_at(region, p, along, beyond) >= 0;
}

void RegionModel::set_segment_state(OpenSegment& seg, real time, real elapsed) const {
  const RegionSetup& setup = regions_[seg.region];
  const real g = config_.gravity;
  const real h_nominal = config_.h_factor * setup.spacing;
  // A column sees the edge as a wide rectangle (friction on the bed only, R = d), so a rating
  // or a normal depth gives the edge's whole discharge and each column its share by width.
  const boundary::Section section = boundary::Section::wide(seg.length);
  using K = boundary::Kind;
  const K kind = seg.condition->kind;
  std::vector<boundary::State> interior(seg.columns);
  std::vector<real> tangential(seg.columns, 0);
  std::vector<std::uint8_t> wet(seg.columns, 0);
  real h_near = h_nominal;
  // The water one smoothing length inside each column's middle (as in 1D: at the line the
  // last particle to cross would feed the state straight back).
  std::vector<real> px(seg.columns), py(seg.columns);
  for (std::size_t k = 0; k < seg.columns; ++k) {
    const real a = (static_cast<real>(k) + 0.5) * seg.column_width;
    px[k] = seg.start[0] + a * seg.tangent[0] - h_nominal * seg.outward[0];
    py[k] = seg.start[1] + a * seg.tangent[1] - h_nominal * seg.outward[1];
  }
  std::vector<FluidSample> samples(seg.columns);
  sample_fluid_points(seg.region, px, py, false, samples);
  for (std::size_t k = 0; k < seg.columns; ++k) {
    const FluidSample& f = samples[k];
    wet[k] = f.weight > 0.3;
    if (!wet[k]) continue;
    h_near = std::max(h_near, f.h_max);
    interior[k] = {f.d, f.u * seg.outward[0] + f.v * seg.outward[1]};
    tangential[k] = f.u * seg.tangent[0] + f.v * seg.tangent[1];
  }
  if (seg.condition->is_interface()) {
    // An interface: the other model's level and velocity at the line (the coupler's stations).
    // Moved towards where the two sides' Riemann invariants meet (couple/characteristic_hand_over.hpp),
    // with this side's water next to the line as the section's mean (the reach has one state across it).
    couple::SectionMomentum section;  // this side's water next to the line, over the wet columns
    real own_velocity = 0, bed = 0;
    for (std::size_t k = 0; k < seg.columns; ++k) {
      bed += seg.column_bed[k] / static_cast<real>(seg.columns);
      if (!wet[k]) continue;
      section.add(interior[k].depth, interior[k].normal_velocity);
      own_velocity += interior[k].normal_velocity;
    }
    const real wet_columns = static_cast<real>(section.columns);
    const real own_mean = wet_columns > 0 ? own_velocity / wet_columns : 0;  // the section's mean velocity out
    // A giving side's momentum excess over the reach's one velocity (couple/momentum_head.hpp):
    // both sides' buffers take the level across the line that carries the momentum flux on.
    // Entering water carries the reach's one velocity, so a receiving side has none.
    const bool giving = !(seg.interface_inward_speed() > 0);
    seg.port.momentum_head = giving ? section.head(g) : 0;
    const couple::PortState p = seg.port.at(0);
    seg.port.set_hand_over(time, wet_columns > 0 ? boundary::State{section.depth / wet_columns, own_mean} : boundary::State{},
                           bed, g);
    const couple::HandOverCorrection& c = seg.port.hand_over;
    // A giving side (its water flows out into the reach) takes from the reach only what a reach
    // knows, the level and the section's mean velocity; how the velocity is spread across the
    // line stays its own water's (each column's departure from the mean and its tangential
    // velocity, one smoothing length inside), as at a subcritical outflow. The reach's one
    // velocity on every column made the line straighten a skewed outflow: the coupled junction
    // lost 6-9 mm less head than the 2D run (cases/junction90/README.md). A receiving side
    // enters with the reach's one velocity, as a reach's water would.
    const real line_velocity = seg.port.line_velocity();
    for (std::size_t k = 0; k < seg.columns; ++k) {
      seg.depth[k] = p.area > 0 ? std::max(p.level + c.level - seg.column_bed[k], real(0)) : 0;
      seg.normal_velocity[k] = line_velocity;
      seg.tangential_velocity[k] = 0;
      if (giving && wet[k]) {
        seg.normal_velocity[k] += interior[k].normal_velocity - own_mean;
        seg.tangential_velocity[k] = tangential[k];
      }
    }
  } else if (kind == K::discharge) {
    // A column whose sample is dry beside wet ones (a wall off the lattice lines leaves a strip
    // without water along it, cases/junction90/README.md) takes the nearest wet column's level
    // and velocity: read as dry it would be fed near-empty particles (1/45 of the normal volume)
    // that collapse the time step.
    const auto apart = [](std::size_t a, std::size_t b) { return a > b ? a - b : b - a; };
    for (std::size_t k = 0; k < seg.columns; ++k) {
      if (wet[k]) continue;
      const std::size_t none = seg.columns;
      std::size_t nearest = none;
      for (std::size_t j = 0; j < seg.columns; ++j)
        if (wet[j] && (nearest == none || apart(j, k) < apart(nearest, k))) nearest = j;
      if (nearest == none) break;  // the whole edge is dry
      const real level = interior[nearest].depth + seg.column_bed[nearest];
      interior[k] = {std::max(level - seg.column_bed[k], real(0)), interior[nearest].normal_velocity};
    }
    // One inflow speed for the whole edge: the discharge spread by depth (characteristic.hpp).
    const real speed = boundary::segment_inflow_speed(
        seg.condition->discharge(time),
        [&](std::size_t k) { return boundary::outgoing_invariant(section, interior[k], g); },
        [&](std::size_t) { return seg.column_width; }, seg.columns, g, [&](std::size_t k, real d) { seg.depth[k] = d; });
    for (std::size_t k = 0; k < seg.columns; ++k) {
      seg.normal_velocity[k] = -speed;
      seg.tangential_velocity[k] = 0;
    }
  } else {
    for (std::size_t k = 0; k < seg.columns; ++k) {
      const real zb = seg.column_bed[k];
      // A dry column lets nothing out; a stage or an inflow fills it.
      const bool active = wet[k] || kind == K::stage || kind == K::supercritical_inflow;
      const boundary::State b =
          active ? seg.condition->state(time, elapsed, section, zb, interior[k], g, seg.memory[k]) : boundary::State{};
      seg.depth[k] = b.depth;
      seg.normal_velocity[k] = b.normal_velocity;
      seg.tangential_velocity[k] = b.normal_velocity > 0 ? tangential[k] : 0;  // inflow enters straight
    }
  }
  seg.buffer_depth = std::min(2 * std::max(h_near, h_nominal) + setup.spacing, 2 * h_cap_ + 2 * setup.spacing);
  seg.port.buffer_depth = seg.buffer_depth;
}

void RegionModel::update_open_boundaries(real time) {
  if (segments_.empty()) return;
  std::vector<real> elapsed(segments_.size());
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    elapsed[k] = time - segments_[k].time;
    segments_[k].time = time;
    set_segment_state(segments_[k], time, elapsed[k]);
  }
  const std::size_t n = store_.size();
  real *kind = store_.data(f_.kind), *x = store_.data(f_.x), *y = store_.data(f_.y);
  const real* m = store_.data(f_.m);
  // Per segment and column (a lane): its buffer particles with their distance beyond the
  // edge (-1: crossed inside).
  std::vector<std::vector<std::vector<std::pair<real, ParticleIndex>>>> lanes(segments_.size());
  for (std::size_t k = 0; k < segments_.size(); ++k) lanes[k].resize(segments_[k].columns);
  std::vector<real> given_now(segments_.size(), 0);  // interfaces: volume given in this step
  auto nearest_segment = [&](std::size_t region, geometry::Point p, real& along) {
    // For a buffer particle that crossed back inside: the segment whose line is nearest.
    int best = -1;
    real best_distance = std::numeric_limits<real>::infinity();
    for (std::size_t k = 0; k < segments_.size(); ++k) {
      const OpenSegment& seg = segments_[k];
      if (seg.region != region) continue;
      const real qx = p[0] - seg.start[0], qy = p[1] - seg.start[1];
      const real b = std::abs(qx * seg.outward[0] + qy * seg.outward[1]);
      if (b < best_distance) {
        best_distance = b;
        best = static_cast<int>(k);
        along = std::clamp(qx * seg.tangent[0] + qy * seg.tangent[1], real(0), seg.length);
      }
    }
    return best;
  };
  // Interfaces: per column, the water particle nearest the line inside (distance, index), for
  // the port's in_transit (couple::Port).
  std::vector<std::vector<std::pair<real, ParticleIndex>>> nearest(segments_.size());
  for (std::size_t k = 0; k < segments_.size(); ++k)
    if (segments_[k].condition->is_interface())
      nearest[k].assign(segments_[k].columns, {std::numeric_limits<real>::infinity(), 0});
  for (std::size_t i = 0; i < n; ++i) {
    if (store_.is_marked(i) || (kind[i] != fluid_kind && kind[i] != buffer_kind)) continue;
    const std::size_t r = region_of(i);
    real along = 0, beyond = 0;
    int k = segment_at(r, {x[i], y[i]}, along, beyond);
    if (kind[i] == fluid_kind && k < 0) {
      for (std::size_t q = 0; q < segments_.size(); ++q) {
        const OpenSegment& seg = segments_[q];
        if (nearest[q].empty() || seg.region != r) continue;
        const real qx = x[i] - seg.start[0], qy = y[i] - seg.start[1];
        const real inside = -(qx * seg.outward[0] + qy * seg.outward[1]);
        const real a = qx * seg.tangent[0] + qy * seg.tangent[1];
        if (inside < 0 || a < 0 || a > seg.length) continue;
        const std::size_t c = std::min(static_cast<std::size_t>(a / seg.column_width), seg.columns - 1);
        if (inside < nearest[q][c].first) nearest[q][c] = {inside, static_cast<ParticleIndex>(i)};
      }
    }
    if (kind[i] == fluid_kind) {
      if (k < 0) continue;
      kind[i] = buffer_kind;  // fluid that crossed an open edge leaves the region here
      --fluid_count_;
      OpenSegment& seg = segments_[static_cast<std::size_t>(k)];
      (seg.condition->is_interface() ? seg.port.given : seg.outflow) += m[i];
      if (seg.condition->is_interface()) given_now[static_cast<std::size_t>(k)] += m[i];
    }
    if (k < 0) {
      k = nearest_segment(r, {x[i], y[i]}, along);
      beyond = -1;
      if (k < 0) continue;
    }
    const OpenSegment& seg = segments_[static_cast<std::size_t>(k)];
    const std::size_t c = std::min(static_cast<std::size_t>(along / seg.column_width), seg.columns - 1);
    lanes[static_cast<std::size_t>(k)][c].emplace_back(beyond, static_cast<ParticleIndex>(i));
  }
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    OpenSegment& seg = segments_[k];
    const RegionSetup& setup = regions_[seg.region];
    const real dx = setup.spacing, w = seg.column_width;
    // An interface receives through conveyors fed by the volume the other model gave, spread
    // over the columns by their flow area (one velocity across the edge, as the reach has).
    const real port_inward_speed = seg.interface_inward_speed();
    const bool receiving = port_inward_speed > 0;
    const bool conveyor = seg.condition->imposes_inflow() || receiving;
    seg.port.lump = std::max(seg.port.lump, given_now[k]);
    if (!nearest[k].empty()) {
      real in_transit = 0;
      const real* d = store_.data(f_.d);
      for (const auto& [inside, i] : nearest[k]) {
        if (!std::isfinite(inside)) continue;
        const real particle_length = m[i] / d[i] / seg.column_width;  // its plan area over the column's width
        in_transit += couple::in_transit_share(m[i], inside, particle_length);
      }
      seg.port.in_transit = in_transit;
    }
    real fed = 0, fed_area = 0;
    if (receiving) {
      for (std::size_t c = 0; c < seg.columns; ++c) {
        fed_area += seg.depth[c] * w;
        // A column that starts receiving continues its water's row (Conveyor::start_receiving).
        seg.port.fed += seg.conveyors[c].start_receiving(nearest[k][c].first, seg.depth[c] * w, dx);
      }
      fed = seg.port.take(fed_area * port_inward_speed * elapsed[k], elapsed[k], seg.port.relaxation_time(port_inward_speed));
    }
    for (std::size_t c = 0; c < seg.columns; ++c) {
      const real d = seg.depth[c], area = d * w, inward_speed = -seg.normal_velocity[c];
      std::vector<std::pair<real, ParticleIndex>>& lane = lanes[k][c];
      std::sort(lane.begin(), lane.end());
      std::vector<real> beyond(lane.size());
      for (std::size_t j = 0; j < lane.size(); ++j) beyond[j] = lane[j].first;
      boundary::Conveyor::Plan plan;
      real volume = area * dx;
      if (receiving) {
        const real share = fed_area > 0 ? area / fed_area : real(1) / static_cast<real>(seg.columns);
        plan = seg.conveyors[c].advance_fed(beyond, area, fed * share, seg.buffer_depth, dx);
        volume = seg.conveyors[c].particle_volume();
      } else if (conveyor) {
        plan = seg.conveyors[c].advance(beyond, area, inward_speed, elapsed[k], seg.buffer_depth, dx);
        volume = seg.conveyors[c].particle_volume();
      } else if (seg.condition->is_interface()) {
        seg.conveyors[c].stop_receiving();
        // Giving: the lane continues the water's own arrangement (buffer_lane.hpp).
        plan = boundary::keep_lane(beyond, d > 0 ? seg.buffer_depth : real(-1), dx, boundary::Refill::always);
      } else {
        // Stage, rating, free: as in 1D (buffer_lane.hpp).
        plan = boundary::keep_lane(beyond, d > 0 ? seg.buffer_depth : real(-1), dx,
                                   inward_speed > 0 ? boundary::Refill::always : boundary::Refill::when_empty);
      }
      const real a = (static_cast<real>(c) + 0.5) * w;
      for (std::size_t j = 0; j < plan.dropped; ++j) store_.mark_for_removal(lane[j].second);
      const std::size_t passed = plan.dropped + plan.entered;  // lane particles that leave the lane
      for (std::size_t j = plan.dropped; j < passed; ++j) {
        const ParticleIndex i = lane[j].second;
        kind[i] = fluid_kind;  // crosses the edge: fluid, counted at the line
        ++fluid_count_;
        if (receiving) {
          store_.data(f_.m)[i] = volume;  // exactly one conveyor volume per entry (Conveyor::advance_fed)
          store_.data(f_.V)[i] = volume / store_.data(f_.d)[i];
          seg.port.entered += volume;
        } else if (seg.condition->is_interface()) {
          seg.port.given -= m[i];  // back inside a giving lane: the water it was, given back (keep_lane)
        } else {
          seg.inflow += m[i];
        }
        if (lane[j].first >= 0) {  // a conveyor's kinematics left it a hair short of the line
          const real inside = 1e-6 * dx;
          x[i] = seg.start[0] + a * seg.tangent[0] - inside * seg.outward[0];
          y[i] = seg.start[1] + a * seg.tangent[1] - inside * seg.outward[1];
        }
      }
      for (std::size_t j = passed + plan.kept; j < lane.size(); ++j) store_.mark_for_removal(lane[j].second);
      const std::size_t created = plan.positions.size() - plan.kept;
      const std::size_t first = created ? store_.append(created) : store_.size();
      kind = store_.data(f_.kind);
      x = store_.data(f_.x);
      y = store_.data(f_.y);
      m = store_.data(f_.m);
      real *depth = store_.data(f_.d), *u = store_.data(f_.u), *v = store_.data(f_.v);
      const real un = seg.normal_velocity[c], ut = seg.tangential_velocity[c];
      for (std::size_t j = 0; j < plan.positions.size(); ++j) {
        const bool fresh = j >= plan.kept;
        const std::size_t i = fresh ? first + (j - plan.kept) : lane[passed + j].second;
        if (fresh) {
          store_.data(f_.m)[i] = volume;
          store_.data(f_.V)[i] = volume / d;
          store_.data(f_.h)[i] = std::min(config_.h_factor * std::sqrt(volume / d), h_cap_);
          kind[i] = buffer_kind;
          store_.data(f_.region)[i] = static_cast<real>(seg.region);
          store_.data(f_.manning)[i] = setup.manning;
          set_lattice_moments(i);
        }
        if (fresh || conveyor) {  // conveyors re-lay their particles; other lanes keep them where they moved
          x[i] = seg.start[0] + a * seg.tangent[0] + plan.positions[j] * seg.outward[0];
          y[i] = seg.start[1] + a * seg.tangent[1] + plan.positions[j] * seg.outward[1];
        }
        if (seg.condition->is_interface()) {
          if (receiving) store_.data(f_.m)[i] = volume;
          set_interface_buffer_state(seg, c, i);
          continue;
        }
        depth[i] = d;
        u[i] = un * seg.outward[0] + ut * seg.tangent[0];
        v[i] = un * seg.outward[1] + ut * seg.tangent[1];
      }
    }
  }
}

void RegionModel::set_interface_buffer_state(const OpenSegment& seg, std::size_t column, std::size_t i) {
  // Interface buffers carry the other model's state where they sit (the overlap).
  real *x = store_.data(f_.x), *y = store_.data(f_.y), *depth = store_.data(f_.d);
  real *u = store_.data(f_.u), *v = store_.data(f_.v);
  const real d = seg.depth[column], ut = seg.tangential_velocity[column];
  const real deviation = seg.normal_velocity[column] - seg.port.line_velocity();
  const real b = (x[i] - seg.start[0]) * seg.outward[0] + (y[i] - seg.start[1]) * seg.outward[1];
  const couple::PortState p = seg.port.at(b);
  // The depth down to the bed where the particle sits, not at the line: on a sloping bed
  // the line's bed gave the buffer a level step of slope x distance (3 mm over the
  // buffer at S = 1e-3) that pushed the water into the region.
  const couple::HandOverCorrection& c = seg.port.hand_over;
  depth[i] = p.area > 0 ? std::max(p.level + c.level - regions_[seg.region].bed->elevation(x[i], y[i]), real(1e-3) * d) : d;
  u[i] = (p.outward_velocity + c.outward_velocity + deviation) * seg.outward[0] + ut * seg.tangent[0];
  v[i] = (p.outward_velocity + c.outward_velocity + deviation) * seg.outward[1] + ut * seg.tangent[1];
  store_.data(f_.V)[i] = store_.data(f_.m)[i] / depth[i];
  store_.data(f_.h)[i] = std::min(config_.h_factor * std::sqrt(store_.data(f_.V)[i]), h_cap_);
}

void RegionModel::refresh_interface_buffers(real time) {
  bool any = false;
  for (OpenSegment& seg : segments_)
    if (seg.condition->is_interface()) {
      set_segment_state(seg, time, 0);
      any = true;
    }
  if (!any) return;
  const std::size_t n = store_.size();
  const real *kind = store_.data(f_.kind), *x = store_.data(f_.x), *y = store_.data(f_.y);
  std::vector<std::size_t>& refreshed = refreshed_buffers_;
  refreshed.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (kind[i] != buffer_kind || store_.is_marked(i)) continue;
    real along = 0, beyond = 0;
    const int k = segment_at(region_of(i), {x[i], y[i]}, along, beyond);
    if (k < 0) continue;
    const OpenSegment& seg = segments_[static_cast<std::size_t>(k)];
    if (!seg.condition->is_interface()) continue;
    set_interface_buffer_state(seg, std::min(static_cast<std::size_t>(along / seg.column_width), seg.columns - 1), i);
    refreshed.push_back(i);
  }
  derive_particle_state(refreshed);
}

sim::BoundaryTotals RegionModel::boundary_totals() const {
  sim::BoundaryTotals totals;
  for (const OpenSegment& seg : segments_) {
    totals.inflow += seg.inflow;
    totals.outflow += seg.outflow;
    if (seg.condition->is_interface()) totals.exchange += seg.port.exchange();
  }
  return totals;
}

std::vector<sim::BoundarySample> RegionModel::boundary_samples() const {
  std::vector<sim::BoundarySample> samples;
  for (const OpenSegment& seg : segments_) {
    real q = 0, depth = 0, level = 0;
    for (std::size_t c = 0; c < seg.columns; ++c) {
      q -= seg.normal_velocity[c] * seg.depth[c] * seg.column_width;
      depth += seg.depth[c] / static_cast<real>(seg.columns);
      level += (seg.depth[c] + seg.column_bed[c]) / static_cast<real>(seg.columns);
    }
    samples.push_back({seg.condition->name, depth, level, q, seg.condition->is_interface() ? seg.port.entered : seg.inflow,
                       seg.condition->is_interface() ? seg.port.given : seg.outflow});
  }
  return samples;
}

}  // namespace sphswe::swe2d

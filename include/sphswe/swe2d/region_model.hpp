#pragma once
// The 2D (depth-averaged) SPH shallow-water model on one or more regions.
//
// Particles carry a constant water volume m (m^3), depth d (the density analogue), velocity
// U = (u, v) and position r. Equations (MODEL.md 1-3):
//   Dd/Dt = -d div U,   DU/Dt = -g grad(level) - g Sf,   Sf = n^2 U|U| / d^(4/3).
// Discretisation, per particle i over neighbours j (r_ij = r_i - r_j, grad W_ij = r_ij F_ij,
// V_j = m_j / d_j the particle's plan area, h_ij the pair mean, M_i = -sum_j V_j F r_ij (x) r_ij
// the gradient renormalisation matrix, about the identity inside the water):
//   * h_i = h_factor sqrt(m_i / d_i), between a floor (half the nominal h) and a cap
//     (h_cap_factor_2d x the largest initial h, and the grid's h_limit()). A particle whose h
//     would pass the cap (a thin front on a dry bed) splits into 7 on a hexagon (Vacondio,
//     Rogers & Stansby 2012), so the cells stay small and thin water keeps its resolution.
//   * depth by continuity with the renormalised difference divergence
//     div U_i = tr(M_i^-1 sum_j V_j r_ij F (x) (U_j - U_i)), so the relative change of d follows
//     the relative change of the plan area the particles span (MODEL.md trap b); integrated in
//     log form so d stays positive. Plus water-level diffusion 2 beta h_ij c_ij V_j
//     (level*_i - level*_j) F_ij (Antuono et al. 2012, in level as Chang, Chang & Garcia 2021;
//     level* the hydrostatic reconstruction below, so water up a dry slope gives at most its
//     own depth), with the delta-SPH gradient correction at edges of the water; near a shore
//     on a sloping bed it drains at most half the depth per c / h. As an option, depth by
//     summation d_i = sum_j m_j W_ij(h_i) with Newton iterations on h_i (Rodriguez-Paz & Bonet
//     2005; Vacondio et al. 2012).
//   * optionally (physics.depth_consistency_2d = gamma > 0; off by default), the depth tied to
//     the particles' arrangement (MODEL.md section 3, trap b): continuity alone lets a bore's
//     particles leave it with a depth their spacing does not hold (the 2D dam break's 1 m side,
//     compressed four-fold along the flow: 4.13 m by continuity, 3.79 m by their cells). Each
//     moving particle's depth relaxes at gamma c_i / h_i towards what its neighbourhood's cells
//     hold: Dd_i/Dt += gamma (c_i / h_i) d_i (sum_j W_ij V_j / sum_j W_ij cell_j - 1), over the
//     neighbours with a closed power cell (geometry/power_cell.hpp: the Laguerre cell among the
//     water within 2 h, w = V / pi, closed by the nearest wall's line; none next to an open edge
//     or at an edge of the water). The same kernel weights on both sums, so how well the kernel
//     samples a stretched arrangement cancels. Off at rest (the rest switch, squared) and at
//     edges; the volume m is untouched. The sums every pass, the cells every other step
//     (compute_pair_passes), each cell carried in between in proportion to its particle's V (a
//     cell kept as found would lag a compressing or expanding flow).
//   * optionally (physics.shifting_2d = A > 0; off by default), Fickian particle shifting (Lind
//     et al. 2012; the coefficient A h |U| dt of Skillen et al. 2013): after each step a moving
//     water particle moves by dr = -A h_i |U_i| dt grad C_i, C = sum_j V_j W_ij (own h; every
//     neighbour counts, walls' dummies and ghosts included), at most h_i / 10, its depth and
//     velocity moved with it to first order (level by its renormalised slope, the bed exactly,
//     U by its renormalised gradient); m is untouched. Off at edges of the water and shores
//     (one_sided, shore) and within 2 h of a shore (there grad C points out of the water and the
//     shift crowded a shore of Thacker's bowl into a runaway film), fading out where
//     h |grad level| / d passes 0.15 (a bore), so nothing is carried across a jump; a lake at
//     rest is not moved. A flow that compresses or stretches a lattice along one direction (a
//     dam break's rarefied water 2.5 : 1, its shocked water 1 : 4) leaves nothing to even it out
//     across; the shift does, as the water moves. Needs the depth's consistency (the depth
//     follows the moved arrangement; the case files refuse it without) and wants particles of
//     about one volume: across a contact of 10 : 1 volumes it mixes the families (the dam
//     break's uniform lattice: 23 % across the width at the contact).
//     cases/dambreak_channel_2d/README.md.
//   * pressure, the 1D model's formula in vector form (P = g d^2 / 2):
//       -(V_j / d_i) [2 psi_i P_i + g w_ij (level*_j - level*_i)] L_ij grad W_ij(h_ij),
//     which with psi = 1, w = d_ij and L_ij = I / lbar_ij is the conservative (P_i + P_j) / (d_i d_j) form on a flat
//     bed (pair forces antisymmetric: MODEL.md trap a); w = d_i for receding pairs; level* is the
//     hydrostatic reconstruction max(level, max(zb_i, zb_j)) (Audusse et al. 2004); psi fades
//     out where the water is at rest with a flat surface, so a lake at rest over any bed stays
//     exactly at rest, and is off at a shore (an edge held by a rising bed; on a sloping bed
//     0.3 of it is kept, so the shore zone's particles do not pair up), where the level
//     term takes the full matrix renormalisation instead (exact for a planar surface). Moving
//     water left alone on a sloping bed (Shepard sum near its own 1/3) takes the bed's slope
//     (central difference of the bed) the same way, so it slides back instead of coasting.
//     L_ij is the inverse of the pair mean of both particles' bounded moment matrices
//     A = -sum V_j F_ij r (x) r (pair-mean kernel); both terms take it, so the flat-bed pair force
//     stays (P_i + P_j) L_ij grad W, antisymmetric, and the level term is the gradient of a planar
//     surface along every direction (with the scalar part tr(L_ij) / 2 the lanes' 1 % larger
//     along-flow moment made the driving slope of uniform flow 1 % too steep: the channel ran
//     0.25 % shallow, cases/coupled_uniform/README.md).
//     With a scalar A (half its trace, as before) the regulariser's stress follows the particles'
//     arrangement: water entering as the buffers' rows and becoming disordered lost 0.45 % of its
//     depth as head in the first 15 m (the along-flow moment rises 1.7 % over the transverse one;
//     cases/coupled_uniform/README.md). A's eigenvalue spread is kept up to
//     Solver2DConfig::regulariser_anisotropy only, and not at an edge of the water (one_sided),
//     where it is the missing half of the support: a strongly anisotropic support (a shocked
//     family, spacing 0.25 m along by 1 m across) is under-resolved across, and its full inverse
//     disturbs the dam break across the width. At 0 the form is the scalar one.
//   * Monaghan (1992) viscosity, conservative with m_j and the mean depth, approaching pairs.
//   * optionally a turbulence closure, the depth-averaged stress (1/d) div(nu_t d grad U) with
//     nu_t = nu_0 + lambda u* d (a constant plus Elder's bed-shear part, u* from Manning), in
//     Morris et al.'s (1997) form sum_j V_j ((nu d)_i + (nu d)_j) / d_i F r^2 / (r^2 + eta^2) (U_i - U_j)
//     (pair-antisymmetric); off by default. The inviscid model's free shear layers (a junction's
//     separation zone) are damped only by the particles' own disorder without it.
//   * Manning friction semi-implicitly in the velocity update.
//   * time stepping as the 1D model (sim/model.hpp): half-step predictor, rates at n+1/2,
//     velocity kick and position Verlet drift.
// Walls, selectable per wall (outline or island), free slip by default or no slip (dummy and
// mirror walls; repellent walls are free slip only):
//   * dummy particles (Adami, Hu & Adams 2012, the default) in layers outside the wall
//     (geometry::Domain places them, exact on arcs, corners filled). Before each rates pass a
//     dummy takes the Shepard-interpolated water level of the fluid around it (impermeability
//     with a hydrostatic surface; pair-mean kernels, as the rates pass reads it, or the fluid's
//     own where only those reach it: water stretched past the walls' lattice reads it in its
//     moments) and the mirrored fluid velocity (free slip mirrors the normal
//     component, no slip reverses it all); a dummy behind two walls at once (the corner square
//     of a corner the water wraps around) fits neither mirror and stays at rest. Fluid sums see
//     them as neighbours of area dx^2.
//   * mirror (ghost) particles: every step each fluid particle within reach of the wall gets
//     images by plane symmetry across straight edges, radial symmetry across arcs (Colagrossi &
//     Landrini 2003) and point symmetry through convex corners (Ferrari et al. 2009), carrying
//     its depth, volume and level and its mirrored velocity; refreshed before each pass.
//   * repellent particles (Monaghan & Kos 1999): one fixed line on the wall at spacing dx/8,
//     in no SPH sum, exerting two forces on the fluid (pass_repellent_walls):
//     - the pressure the wall's void lacks: the regulariser 2 phi P / d over a support cut by
//       the wall pushes into the void; the wall returns the regulariser of the particles the
//       void would hold, as rows at (k + 1/2) sqrt(V_a) behind each boundary particle
//       (continuous along the wall, discrete across it, as the lattice sees it: within 0.3 % of
//       the cut lattice sums, where the continuum line integral of W misses row 1 by 40 %).
//       The rest switch phi makes it zero at rest, and the level-difference form needs no wall
//       (a flat level has no differences), so the lake stays exactly at rest; next to such a
//       wall the void is not taken for a shore (the regulariser stays on).
//     - a barrier against close approach (Monaghan & Kajtar 2009, eq. 3.1, with Monaghan &
//       Kos's scale c^2): c^2 h_w sum_b db r_ab W(r_ab, h_w) / r_ab^2, range 2 h_w = dx/2, the
//       initial lattice's stand-off, so zero at the start; c fixed (the region's deepest
//       water), so the force depends on position only and conserves energy. Its time-step
//       limit is dt <= 0.25 sqrt(h / |a|) (Monaghan 1992).
//     Free slip only: the force is normal to a straight wall, with nothing tangential to hold.
//     Nothing completes the level term or the viscosity beyond the wall, so moving water next to
//     it is less accurate than with dummy or mirror walls (cases/dambreak_channel_2d/README.md).
// A particle that still crosses a wall in a step is reflected back with its normal velocity
// reversed, so no volume leaves a closed region.
//
// Open boundaries (boundary/boundary_condition.hpp) on straight edges of a region's outline:
// the edge is divided into columns about a spacing wide; beyond it a buffer strip at least a
// kernel support deep (2 max h + one spacing) holds buffer particles carrying the boundary
// state of their column (depth and normal velocity from the imposed datum and the outgoing
// characteristic of the water one smoothing length inside the column; tangential velocity
// from that water for outflows, zero for inflows). A discharge is spread over the columns by
// one inflow speed for the whole edge (q = U d, characteristic.hpp). Each column of an inflow
// is a conveyor as in 1D (fixed particle volume, phase advanced by the column's inflow
// volume), so exactly one particle enters per particle volume of inflow. Fluid that crosses an
// open edge becomes buffer (outflow += its volume), buffer beyond the strip is removed, buffer
// that crosses in becomes fluid (inflow += its volume): the ledger is counted at the line.
// The walls next to an open edge continue beyond it with dummy particles along the buffer
// strip, so the buffer is walled like the water. Open edges need dummy walls on their outline.
//
// Storage: one ParticleStore ("particles2d") for the fluid, dummy, mirror and buffer particles
// of every region; `kind` (0 fluid, 1 dummy, 2 mirror ghost, 3 buffer) tells them apart and
// pairs of different regions are masked out. Repellent particles are fixed and take part in no
// SPH sum: they are kept per region in their own cell list (RepellentLine), not in the store.
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sphswe/boundary/boundary_condition.hpp"
#include "sphswe/boundary/buffer_lane.hpp"
#include "sphswe/geometry/domain.hpp"
#include "sphswe/neighbour/neighbour_search.hpp"
#include "sphswe/sim/model.hpp"
#include "sphswe/sim/scheme_config.hpp"
#include "sphswe/swe2d/bed.hpp"

namespace sphswe::swe2d {

/// Initial water inside `polygon` (the whole region if none): depth or level, velocity.
struct InitialWater2D {
  std::optional<geometry::Outline> polygon;
  std::optional<real> depth, level;
  real level_curvature = 0;              ///< level + curvature |p - centre|^2: a paraboloid surface
  std::array<real, 2> level_centre{};
  std::array<real, 2> velocity{};
};

/// How a wall is represented (MODEL.md section 4; the seed compares them).
enum class WallKind {
  dummy,      ///< layers of dummy particles outside the wall (Adami, Hu & Adams 2012)
  mirror,     ///< ghost images of the fluid, plane symmetry at edges and point symmetry at corners
  repellent,  ///< one line of boundary particles on the wall exerting a short-range force (Monaghan & Kos 1999)
};

struct WallSetup {
  WallKind kind = WallKind::dummy;
  bool no_slip = false;  ///< free slip by default (the seed: no slip separates at a bend's inner wall)
};

/// An open boundary on a straight edge of the region's outline.
struct OpenEdgeSetup {
  std::size_t edge = 0;  ///< outline edge k (vertex k to vertex k + 1)
  boundary::BoundaryCondition condition;
};

struct RegionSetup {
  std::string name;
  std::shared_ptr<const geometry::Domain> domain;
  std::shared_ptr<const Bed2D> bed;
  real manning = 0;  ///< Manning n (s/m^(1/3))
  real spacing = 1;  ///< lattice spacing of fluid and dummy particles (equal_mass: of the deepest water), m
  bool equal_mass = false;  ///< equal particle volumes: spacing dx sqrt(d_max / d) per depth piece
  std::vector<InitialWater2D> initial;  ///< later entries win where they overlap
  std::vector<WallSetup> walls;         ///< per wall: 0 the outer outline, 1 + k island k (missing: defaults)
  int wall_layers = 3;                  ///< dummy layers, each spacing thick
  std::vector<OpenEdgeSetup> open_edges;  ///< open boundaries (the other edges are walls)
};

struct Solver2DConfig : sim::SchemeConfig {
  real h_cap_factor = 4.0;  ///< h <= h_cap_factor x largest initial h (cells follow the cap)
  bool simd = true;         ///< pair passes over SIMD batches (false: the same pair bodies, one candidate at a time)
  /// How anisotropic a neighbourhood's pair-mean moments may be (eigenvalue spread over their
  /// mean) and still be corrected in full by the pressure's tensor renormalisation; beyond it
  /// the spread is corrected only this far (physics.regulariser_anisotropy_2d). 0: the scalar
  /// renormalisation.
  real regulariser_anisotropy = 0.05;
  /// Turbulence closure nu_t = eddy_viscosity + elder_coefficient u* d, u* = sqrt(g) n |U| / d^(1/6)
  /// (physics.eddy_viscosity_2d, physics.elder_coefficient_2d; both 0: none).
  real eddy_viscosity = 0, elder_coefficient = 0;
  /// Rate (in units of c / h) at which the depth relaxes to the depth the particles' arrangement
  /// implies (physics.depth_consistency_2d; 0: off). See the header.
  real depth_consistency = 0;
  /// Particle shifting coefficient A (physics.shifting_2d; 0: off): moving water's particles
  /// move by -A h |U| dt grad C each step. See the header.
  real shifting = 0;
  bool turbulent() const noexcept { return eddy_viscosity > 0 || elder_coefficient > 0; }
};

class RegionModel final : public sim::Model {
 public:
  RegionModel(std::vector<RegionSetup> regions, Solver2DConfig config);
  ~RegionModel() override;
  RegionModel(RegionModel&&) noexcept;

  std::string key() const override { return "2d"; }
  ParticleStore& store() override { return store_; }
  const ParticleStore& store() const override { return store_; }
  std::size_t water_particle_count() const override { return fluid_count_; }
  StageSpec stage(sim::StepPhase phase, const sim::StepContext& context) override;
  void initialise() override;
  real stable_dt(real cfl) const override;
  std::string describe_limiting_particle(real cfl) const override;
  void check_health(real time) const override;
  void refresh_output_fields() override;
  real stored_volume() const override;
  sim::BoundaryTotals boundary_totals() const override;
  std::vector<sim::BoundarySample> boundary_samples() const override;
  sim::ProbeColumns probe_columns() const override;
  std::vector<real> sample(const sim::ProbePoint& point) const override;
  couple::Port* interface_port(const std::string& name) override;
  std::vector<couple::PortState> sample_inside(const std::string& name, std::span<const real> inside) const override;
  void refresh_interface_buffers(real time) override;

  std::size_t region_index(const std::string& name) const;
  const RegionSetup& region(std::size_t r) const { return regions_[r]; }
  std::size_t region_count() const noexcept { return regions_.size(); }
  std::size_t fluid_count() const noexcept { return fluid_count_; }
  std::size_t split_count() const noexcept { return split_count_; }
  const NeighbourSearch& neighbour_search() const noexcept { return search_; }
  /// Neighbour update + rates now (tests and benchmarks; the stages do this in a run).
  void compute_rates();
  /// The two halves of compute_rates, the derive and rates phases of a step (sim/model.hpp):
  /// the per-particle state (and the summation depth, with the dummies it needs), then the
  /// dummies' state and the pair passes.
  void derive_for_rates();
  void pair_rates();
  /// Only the two SPH pair passes (moments and rates) over the current state (benchmarks).
  void compute_pair_passes();
  /// One whole step outside the stage graph (tests, benchmarks).
  void step(real dt);
  /// Pair interactions (candidate pairs inside the kernel support) of one rates pass.
  std::size_t count_pairs() const;

  /// Shepard sums over the fluid of region r at p (and its buffers with `with_buffer`): depth,
  /// velocity, weight, largest h.
  struct FluidSample {
    real d = 0, u = 0, v = 0, level = 0, weight = 0, h_max = 0;
  };
  /// At one point (the probes).
  FluidSample sample_fluid(std::size_t r, real px, real py, bool with_buffer = false) const;
  /// At the points (px[k], py[k]), a batch of them at a time (out: one per point): the
  /// coupler's stations and the open edges' interior samples, points close together.
  void sample_fluid_points(std::size_t r, std::span<const real> px, std::span<const real> py, bool with_buffer,
                           std::span<FluidSample> out) const;

  struct Fields {
    FieldId x, y, h, V, d, u, v, level, c, P, phi, zb, Axx, Axy, Ayy, gx, gy, one_sided, shore, kind, region, nud;  // hot
    FieldId m, inv_lbar, div, x0, y0, u0, v0, d0, dudt, dvdt, dddt, manning, nx, ny, no_slip, corner, speed;  // cold
    FieldId parent, image, qx, qy;  // cold: mirror ghosts
    FieldId wall_a;                 // cold: |acceleration| from repellent walls (its time-step limit)
    FieldId cell, cell_next, fill_error;  // cold: the depth's consistency with the arrangement
    FieldId shift_gx, shift_gy, shift_gu, shift_gv, shift_edge, shift_weight;  // cold: particle shifting
  };
  const Fields& fields() const noexcept { return f_; }

 private:
  void place_particles(std::size_t r);
  void set_lattice_moments(std::size_t i);  ///< A and M of a full lattice support
  void split_thin_particles();
  void update_neighbours(real lookahead);
  /// Volume, level, celerity, h, ... from the depth: every fluid and buffer particle, or those in `only`.
  void derive_particle_state(std::span<const std::size_t> only = {});
  /// The dummy walls' state and the mirror ghosts, from the water's.
  void update_wall_state();
  // The pair passes skip candidate batches with no lane within its pair's support x
  // max(h_i, h_j) (for_each_candidate_within_2d): every pair term is a kernel of h_i, h_j or
  // their mean, so the sums are the same bit for bit.
  template <class T>
  void pass_wall_state();
  /// What pass_kernel_moments does for the depth's consistency: nothing, the fill error from
  /// the cells the last pass found, or that and the cells for the next passes.
  enum class Consistency { off, fill, fill_and_cells };
  /// Shifting: also grad C and its products with the velocity gradient (shift_particles).
  template <class T, Consistency Consistent, bool Shifting>
  void pass_kernel_moments();
  struct CellGenerator {
    real r2;          ///< squared distance from the particle
    std::uint32_t j;  ///< its index
  };
  /// Area of particle i's power cell among `generators`, closed by the nearest wall; 0 if it is
  /// not closed (geometry/power_cell.hpp).
  real power_cell_area(std::size_t i, std::span<CellGenerator> generators) const;
  static constexpr std::size_t max_cell_generators = 128;
  template <class T, bool Turbulent>
  void pass_rates();
  void set_eddy_viscosity();
  void regenerate_mirror_ghosts(real range);
  void remap_ghost_parents();
  void refresh_mirror_ghosts(bool derived);
  void pass_repellent_walls();
  template <class T>
  void summation_depth();
  void predict(real dt);
  void correct(real dt);
  void reflect_at_walls();
  void shift_particles(real dt);
  /// An open edge: geometry, columns, the boundary state per column, conveyors, totals.
  struct OpenSegment {
    std::size_t region = 0, edge = 0;
    const boundary::BoundaryCondition* condition = nullptr;
    geometry::Point start{}, tangent{}, outward{};  ///< outward: unit normal out of the water
    real length = 0, column_width = 0, buffer_depth = 0;
    std::size_t columns = 0;
    std::vector<real> depth, normal_velocity, tangential_velocity;  ///< per column (u_n outward)
    std::vector<real> column_bed;                                  ///< per column: bed elevation at its middle on the line
    std::vector<boundary::Conveyor> conveyors;                     ///< per column of an inflow
    std::vector<boundary::BoundaryCondition::Memory> memory;       ///< per column: relaxed kinds
    real time = 0, inflow = 0, outflow = 0;  ///< time of the last update (s); cumulative volumes (m^3)
    couple::Port port;                       ///< an interface's (condition->is_interface())
    /// An interface's velocity into this side at the line (the other model's), 0 for other kinds;
    /// above 0 the interface receives (conveyors fed by the given volume), otherwise it gives.
    real interface_inward_speed() const noexcept { return condition->is_interface() ? -port.at(0).outward_velocity : 0; }
  };
  /// The open segment of interface boundary `name`, or nullptr.
  const OpenSegment* find_interface(const std::string& name) const noexcept;
  void place_open_boundary_walls(std::size_t r);
  void update_open_boundaries(real time);
  /// The boundary state of every column, `elapsed` after the last one.
  void set_segment_state(OpenSegment& segment, real time, real elapsed) const;
  /// An interface buffer particle i in column `column` of `segment` takes the other model's
  /// state where it sits (the port's stations and hand-over).
  void set_interface_buffer_state(const OpenSegment& segment, std::size_t column, std::size_t i);
  /// The open segment whose buffer strip holds p (beyond the edge, within its length), or -1;
  /// `along` and `beyond` are p's coordinates along the edge and out of the water.
  int segment_at(std::size_t region, geometry::Point p, real& along, real& beyond) const noexcept;
  bool crossed_open_edge(std::size_t region, geometry::Point p) const noexcept;
  /// Whether edge `edge` of region `region`'s outline is an open boundary (segments_).
  bool is_open_edge(std::size_t region, std::size_t edge) const noexcept;
  std::size_t region_of(std::size_t i) const noexcept { return static_cast<std::size_t>(store_.data(f_.region)[i]); }
  bool is_wall(std::size_t i) const noexcept { return store_.data(f_.kind)[i] != 0; }

  std::vector<RegionSetup> regions_;
  std::vector<std::size_t> refreshed_buffers_;  ///< refresh_interface_buffers' particles (kept for its capacity)
  std::vector<real> h_floor_;
  Solver2DConfig config_;
  ParticleStore store_;
  Fields f_{};
  NeighbourSearch search_;
  real h_cap_ = 0;
  std::uint64_t pair_passes_ = 0;  ///< compute_pair_passes calls (the depth's consistency finds cells on every fourth)
  real lattice_inv_lbar_ = 1;  ///< 1 / lbar of a full lattice support (sph/lattice_renormalisation.hpp); dummies and buffers take A = I / it
  real min_split_volume_ = 0;
  std::vector<std::vector<bool>> mirror_walls_;  ///< per region, per wall: mirror ghosts?
  std::vector<bool> region_has_mirror_;
  /// Repellent particles of one region: fixed points on the wall, binned once in a dense grid
  /// of cells `cell` wide (CSR: points of cell k are [cell_start[k], cell_start[k + 1])).
  struct RepellentLine {
    std::vector<real> x, y, nx, ny, length;  ///< position, normal into the water, part length db
    real h_w = 0, c2 = 0;                    ///< barrier: smoothing length and fixed scale c^2
    real x0 = 0, y0 = 0, cell = 1;
    std::int64_t columns = 0, rows = 0;
    std::vector<std::uint32_t> cell_start;
  };
  std::vector<RepellentLine> repellent_;  ///< per region (empty: no repellent wall)
  bool has_mirror_ = false, has_repellent_ = false;
  bool shift_sums_due_ = false;  ///< set by predict, cleared by correct: the next pair passes feed the shift
  std::size_t fluid_count_ = 0, split_count_ = 0;
  real step_time_ = 0;  ///< the clock of step() (tests, benchmarks): open boundaries read the time
  std::vector<OpenSegment> segments_;
};

}  // namespace sphswe::swe2d

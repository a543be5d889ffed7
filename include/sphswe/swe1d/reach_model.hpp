#pragma once
// The 1D (area-averaged) SPH shallow-water model on one or more reaches.
//
// Particles carry a constant water volume m (the "mass" in units of rho_w, m^3), a wetted
// area A (the density analogue, m^2), velocity u and chainage s. Equations (MODEL.md 1-3):
//   DA/Dt = -A du/ds,   Du/Dt = -g d(level)/ds - g Sf,   Sf = n^2 u|u| / R^(4/3).
// Discretisation, per particle i over neighbours j (r = s_i - s_j, W' = dW/ds_i = r F,
// V_j = m_j / A_j, h_ij and A_ij pair means, L = -sum_j V_j r^2 F the gradient renormalisation):
//   * smoothing length h_i = h_factor m_i / A_i, between a floor (half the nominal h) and a
//     cap (h_cap_factor x the largest initial h, and the grid's h_limit). A particle whose h
//     would pass the cap splits in two (half the volume each), so thin fronts keep particles.
//   * area by continuity, DA_i/Dt = -A_i (du/ds)_i with the renormalised difference divergence
//     (du/ds)_i = sum_j V_j (u_j - u_i) W'_ij / L_i, so the relative change of A follows the
//     relative change of the particle spacing (MODEL.md trap b; without it A drifts from the
//     spacing by a fixed offset); integrated in log form, A = A0 exp(dt (DA/Dt)/A), so it can
//     never turn negative. Plus level diffusion 2 beta h_ij c_ij V_j B_ij (level_i - level_j) F_ij
//     (Antuono et al. 2012, in water-surface level as Chang, Chang & Garcia 2021, so a lake at
//     rest stays at rest), with the delta-SPH gradient correction at edges of the water, in
//     full within a kernel support of a shore (a sloping surface neither drains nor fills it).
//     As an option, area by summation A_i = sum_j m_j W_ij(h_i) with Newton iterations on h_i
//     (Rodriguez-Paz & Bonet 2005; Vacondio et al. 2012).
//   * pressure, one formula (P = g I1(d), the hydrostatic thrust):
//       -(V_j / A_i) [2 psi_i P_i + g w_ij (level*_j - level*_i)] W'_ij(h_ij) / Lbar_ij.
//     With psi = 1 and w = A_ij it is the conservative (P_i + P_j) form on a flat prismatic
//     bed: pair forces are antisymmetric, momentum is conserved and shock states are right
//     (MODEL.md trap a). w = A_ij for approaching pairs (compression, shocks) and w = A_i for
//     receding ones (the velocity form, which does not over-drive a thin front). level* is
//     the hydrostatic reconstruction max(level, max(zb_i, zb_j)) (Audusse et al. 2004). With
//     psi = 0 the term is the level-difference form, exactly zero for a flat surface over any
//     bed and section. psi_i, the weight of the regulariser 2 P_i sum_j V_j W'_ij, is 1 in
//     moving water and fades out quadratically where the water is at rest with a flat surface
//     (|u|/c and h |d level/ds| / d below rest_threshold), and is off at an edge held by a
//     rising shore; so a lake at rest stays exactly at rest (physics.pressure = well_balanced).
//     At such a shore (weight shore_i) the pair level term gives way to -g (d level/ds)_i,
//     i's renormalised slope sum_j V_j (level_j - level_i) W'_ij(h_i) / L_i, exact for a planar
//     surface even one-sided, so the shoreline moves with the water body (Thacker's bowl).
//   * artificial viscosity (Monaghan 1992), conservative with m_j and the mean area:
//     -sum_j m_j Pi_ij W'_ij(h_ij), Pi_ij = -alpha c_ij h_ij u_ij r / (A_ij (r^2 + 0.01 h_ij^2))
//     for approaching pairs.
//   * Manning friction semi-implicitly in the velocity update: u = (u0 + dt a)/(1 + dt g n^2 |u| / R^(4/3)).
//   * time stepping (sim/model.hpp): half-step predictor with the rates at n, rates at n+1/2,
//     then u(n+1) = u(n) + dt a(n+1/2) and s(n+1) = s(n) + dt (u(n) + u(n+1))/2 (position
//     Verlet, stable for oscillations where the explicit midpoint rule amplifies them).
// Closed reach ends (walls) mirror the particles within reach of the wall: ghost at
// 2 s_wall - s_j with -u_j and the same area, level and mass.
// Open reach ends (boundary/boundary_condition.hpp) hold a buffer of particles beyond the end,
// at least a kernel support deep (2 max h + one spacing), carrying the boundary state (area
// and velocity from the imposed datum and the outgoing characteristic of the water next to
// the end, sampled by a Shepard sum at the end). Buffer particles move with that velocity and
// take no rates. Each step, before the neighbour update: a buffer particle that has crossed
// into the reach becomes water (inflow += its volume), water that has crossed out becomes
// buffer (outflow += its volume), buffer particles beyond the buffer depth are removed, and
// where the boundary velocity points into the reach new buffer particles (volume A_b x
// spacing, one spacing apart) enter at the far side, so the inflow is A_b u_b = Q. The
// ledger is thus counted at the boundary line, particle by particle.
//
// Storage: one ParticleStore ("particles1d") for all reaches; the neighbour grid works on
// the global chainage sg = offset(reach) + s, with gaps between reaches wider than any
// kernel support so particles of different reaches never meet.
#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sphswe/boundary/boundary_condition.hpp"
#include "sphswe/boundary/buffer_lane.hpp"
#include "sphswe/neighbour/neighbour_search.hpp"
#include "sphswe/sim/model.hpp"
#include "sphswe/sim/scheme_config.hpp"
#include "sphswe/swe1d/reach.hpp"

namespace sphswe::swe1d {

/// Initial water on [from, to) of a reach: depth or level, velocity or discharge.
struct InitialPiece {
  real from = 0, to = 0;
  std::optional<real> depth, level;
  real level_slope = 0;  ///< d(level)/ds when the level is given (a planar surface)
  std::optional<real> velocity, discharge;
};

struct ReachSetup {
  std::shared_ptr<const Reach> reach;
  real manning = 0;  ///< Manning n (s/m^(1/3))
  /// Open ends; none: a wall.
  std::optional<boundary::BoundaryCondition> upstream_boundary, downstream_boundary;
  std::vector<InitialPiece> initial;
  real spacing = 1;  ///< particle spacing where the area is largest (equal mass) or everywhere (uniform), m
  bool equal_mass = true;
};

struct Solver1DConfig : sim::SchemeConfig {
  real h_cap_factor = 8.0;  ///< h <= h_cap_factor * largest initial h
};

class ReachModel final : public sim::Model {
 public:
  ReachModel(std::vector<ReachSetup> reaches, Solver1DConfig config);
  ~ReachModel() override;
  ReachModel(ReachModel&&) noexcept;

  std::string key() const override { return "1d"; }
  ParticleStore& store() override { return store_; }
  const ParticleStore& store() const override { return store_; }
  StageSpec stage(sim::StepPhase phase, const sim::StepContext& context) override;
  void initialise() override;
  real stable_dt(real cfl) const override;
  std::string describe_limiting_particle(real cfl) const override;
  void check_health(real time) const override;
  void refresh_output_fields() override;
  real stored_volume() const override;
  sim::BoundaryTotals boundary_totals() const override;
  std::vector<sim::BoundarySample> boundary_samples() const override;
  std::size_t water_particle_count() const override { return water_count_; }
  sim::ProbeColumns probe_columns() const override;
  std::vector<real> sample(const sim::ProbePoint& point) const override;
  couple::Port* interface_port(const std::string& name) override;
  std::vector<couple::PortState> sample_inside(const std::string& name, std::span<const real> inside) const override;
  void refresh_interface_buffers(real time) override;

  /// Index of a reach by name; throws InputError if unknown.
  std::size_t reach_index(const std::string& name) const;
  const Reach& reach(std::size_t r) const { return *reaches_[r].reach; }
  std::size_t reach_count() const noexcept { return reaches_.size(); }
  const NeighbourSearch& neighbour_search() const noexcept { return search_; }
  std::size_t split_count() const noexcept { return split_count_; }
  /// Runs neighbour update + rates now (tests and tools; the stages do this in a run).
  void compute_rates();
  /// The two halves of compute_rates, the derive and rates phases of a step (sim/model.hpp).
  void derive_for_rates();
  void pair_rates();
  /// One whole step outside the stage graph (tests).
  void step(real dt);

  struct Fields {
    FieldId sg, h, m, u, A, level, c, phi, P, inv_l, inv_lbar, div, grad_level, one_sided, shore, zb, B;  // hot
    FieldId s, x, y, d, Q, reach, role, sg0, u0, A0, dudt, dAdt, blend_k, blend_t, radius, manning;  // cold
  };
  const Fields& fields() const noexcept { return f_; }

 private:
  void place_particles(std::size_t r);
  void split_thin_particles();
  void update_neighbours(real lookahead);
  /// Depth, level, celerity, h, ... from the area: every particle, or those in `only`.
  void derive_particle_state(std::span<const std::size_t> only = {});
  void pass_kernel_moments();
  void pass_rates();
  void summation_area();
  void predict(real dt);
  void correct(real dt);
  void reflect_at_walls();
  /// An open end: its condition, the boundary state of this step and its volume totals.
  struct OpenEnd {
    std::size_t reach = 0;
    bool upstream = true;
    const boundary::BoundaryCondition* condition = nullptr;
    real depth = 0, area = 0, velocity = 0, level = 0;  ///< boundary state (velocity along +s)
    real buffer_depth = 0;                             ///< how far the buffer reaches beyond the end (m)
    real inflow = 0, outflow = 0;                      ///< cumulative volumes (m^3)
    real time = 0;                                     ///< time of the last update (s)
    boundary::Conveyor conveyor;                       ///< the buffer of an inflow end
    boundary::BoundaryCondition::Memory memory;        ///< the relaxed kinds' incoming invariant
    couple::Port port;                                 ///< an interface's (condition->is_interface())
    /// The boundary velocity into the reach (m/s).
    real inward_speed() const noexcept { return upstream ? velocity : -velocity; }
    /// An interface taking water from the other model (its buffer a conveyor fed by the given volume).
    bool receiving() const noexcept { return condition->is_interface() && inward_speed() > 0; }
  };
  /// The open end of interface boundary `name`, or nullptr.
  const OpenEnd* find_interface(const std::string& name) const noexcept;
  /// Buffer particle i takes its end's state: area, velocity and h (an interface's: the other
  /// model's where i sits).
  void set_buffer_state(const OpenEnd& end, std::size_t i) noexcept;
  /// An interface's area where the other model's state is `p` above the bed `bed`, moved by the
  /// hand-over correction `c` (at the line, or where a buffer particle sits).
  static real corrected_area(const OpenEnd& end, const StationSeries& sections, const SectionBlend& blend,
                             const couple::PortState& p, const couple::HandOverCorrection& c, real bed) noexcept;
  /// Boundary states, conversions between water and buffer, removal and creation (header).
  void update_open_boundaries(real time);
  /// The boundary state of this step, `elapsed` after the last one.
  void set_boundary_state(OpenEnd& end, real time, real elapsed) const;
  /// Every buffer particle (of an interface, with `interfaces_only`) takes its end's state
  /// (after the summation depth, which has none; after the coupler's stations). Returns them.
  const std::vector<std::size_t>& apply_boundary_states(bool interfaces_only = false);
  /// The open end whose buffer holds particle i (beyond an end of its reach), or -1.
  int open_end_of(std::size_t i) const noexcept;
  bool is_wall(std::size_t r, bool upstream) const noexcept { return end_index_[r][upstream ? 0 : 1] < 0; }
  /// Bed elevation, extended beyond the reach ends with the end slope (buffer particles).
  real bed_at(std::size_t r, const SectionBlend& blend, real s) const noexcept;
  real wall_position(std::size_t r, bool upstream) const noexcept;
  /// Particles within two cells inside the end of reach r (a superset of a kernel support).
  IndexRange wall_zone(std::size_t r, bool upstream) const noexcept;
  /// body(i, j, wall): i near a wall, j's mirror image in it (walls are mirror ghosts).
  template <class PairBody>
  void for_each_wall_pair(PairBody&& body) const;
  std::size_t reach_of(std::size_t i) const noexcept { return static_cast<std::size_t>(store_.data(f_.reach)[i]); }

  std::vector<ReachSetup> reaches_;
  std::vector<real> offset_;  ///< global chainage of each reach's s = 0
  std::vector<real> h_floor_;  ///< smallest h per reach (m)
  std::vector<std::size_t> applied_buffers_;  ///< apply_boundary_states' particles (kept for its capacity)
  std::vector<real> min_split_volume_;  ///< no split below this volume, per reach (m^3)
  std::size_t split_count_ = 0;
  real step_time_ = 0;  ///< the clock of step() (tests, benchmarks): open boundaries read the time
  std::size_t water_count_ = 0;  ///< particles with role 0, kept as they split and convert
  std::vector<OpenEnd> open_ends_;
  std::vector<std::array<int, 2>> end_index_;      ///< per reach: open end index (upstream, downstream), -1: wall
  std::vector<std::array<real, 2>> end_bed_slope_;  ///< per reach: dzb/ds at s = 0 and s = length
  Solver1DConfig config_;
  ParticleStore store_;
  Fields f_{};
  NeighbourSearch search_;
  real h_cap_ = 0;
  real lattice_inv_lbar_ = 1;  ///< 1 / lbar of a regular row (sph/lattice_renormalisation.hpp): a giving interface buffer's
  struct Scratch;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace sphswe::swe1d

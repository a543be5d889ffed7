#pragma once
// What the simulation driver needs from a particle model (1D reaches, 2D regions).
//
// A step is the explicit midpoint form of the modified Verlet scheme (Molteni & Colagrossi
// 2009, as in the seed): with rates R(q) of the state q = (position, velocity, depth/area),
//   predict:    q(n+1/2) = q(n) + dt/2 R(q(n))      (R(q(n)) kept from the previous step)
//   derive_mid, rates_mid:  R(q(n+1/2))
//   correct:    q(n+1)   = q(n) + dt R(q(n+1/2))
//   derive_end, rates_end:  R(q(n+1))                (feeds the next predict and the next dt)
// A rates evaluation is two phases: derive (the per-particle state the pair sums read: depth,
// level, celerity, h) and rates (the pair passes). Each model contributes one stage per phase;
// the driver puts the coupler's stages between derive and rates (couple/coupler.hpp), and the
// stage graph runs models side by side where their declared fields do not conflict.
#include <functional>
#include <string>
#include <vector>

#include <span>

#include "sphswe/core/particle_store.hpp"
#include "sphswe/couple/port.hpp"
#include "sphswe/sched/stage_graph.hpp"

namespace sphswe::sim {

enum class StepPhase { neighbours, predict, derive_mid, rates_mid, correct, derive_end, rates_end };

/// Every phase of a step, in order.
inline constexpr StepPhase step_phases[] = {StepPhase::neighbours, StepPhase::predict,  StepPhase::derive_mid,
                                           StepPhase::rates_mid,  StepPhase::correct,  StepPhase::derive_end,
                                           StepPhase::rates_end};

/// Written by the driver before each step; read by every stage of that step.
struct StepContext {
  real time = 0;  ///< simulated time at the start of the step (s)
  real dt = 0;    ///< step length (s)
};

/// Cumulative volumes through a model's boundaries since the start (m^3).
struct BoundaryTotals {
  real inflow = 0;    ///< entered through open boundaries
  real outflow = 0;   ///< left through open boundaries
  real exchange = 0;  ///< received from the other model at 1D-2D interfaces (negative: given)
};

/// The state at one open boundary, for probes/boundary_<name>.csv.
struct BoundarySample {
  std::string name;
  real depth = 0, level = 0;  ///< boundary state (m)
  real discharge = 0;         ///< imposed or resulting discharge into the domain (m^3/s)
  real inflow = 0, outflow = 0;  ///< cumulative volumes through this boundary (m^3)
};

/// One sampled point of a gauge or a profile; which columns exist depends on the model.
struct ProbeColumns {
  std::vector<std::string> names;  ///< e.g. "d", "level", "u"
  std::vector<std::string> units;
};

/// Where a gauge or a profile sample sits.
struct ProbePoint {
  std::string reach;  ///< 1D: reach name
  real s = 0;         ///< 1D: chainage along the reach (m)
  real x = 0, y = 0;  ///< 2D: position (m)
};

class Model {
 public:
  virtual ~Model() = default;
  /// Prefix of this model's field names in stage declarations ("1d", "2d").
  virtual std::string key() const = 0;
  virtual ParticleStore& store() = 0;
  virtual const ParticleStore& store() const = 0;
  /// Particles that carry water (the store may also hold wall particles and ghosts).
  virtual std::size_t water_particle_count() const { return store().size(); }

  /// The model's stage for `phase`, closing over `context`.
  virtual StageSpec stage(StepPhase phase, const StepContext& context) = 0;
  /// Neighbour search and rates for the initial state, before the first step.
  virtual void initialise() = 0;
  /// Largest stable step from the last rates (CFL and positivity), s.
  virtual real stable_dt(real cfl) const = 0;
  /// Particle and place with the smallest stable step, for a time-step collapse message.
  virtual std::string describe_limiting_particle(real cfl) const = 0;
  /// Throws NumericalFailure naming particle, place and time if the state is not finite
  /// or a depth is negative. The driver calls it before the first step and after every
  /// step, so stages may take a finite state as given.
  virtual void check_health(real time) const = 0;
  /// Fills output-only fields (chainage, x, y, discharge, ...) before a frame is written.
  virtual void refresh_output_fields() = 0;

  /// Water volume held by the particles (m^3).
  virtual real stored_volume() const = 0;
  virtual BoundaryTotals boundary_totals() const = 0;
  /// One entry per open boundary (none for closed models).
  virtual std::vector<BoundarySample> boundary_samples() const { return {}; }

  /// The port of the interface boundary `name` ([[interface]]), or nullptr if it has none.
  virtual couple::Port* interface_port(const std::string& /*name*/) { return nullptr; }
  /// The model's water at distances `inside` from the line of interface boundary `name`,
  /// integrated over the section; outward_velocity points out of this model.
  virtual std::vector<couple::PortState> sample_inside(const std::string& /*name*/,
                                                       std::span<const real> /*inside*/) const {
    return {};
  }
  /// Every interface buffer particle takes the other model's state from its port's present
  /// stations, and its derived state with it; this side's own water (the hand-over) is sampled
  /// at `time`. The coupler calls it between derive and rates (couple/coupler.hpp).
  virtual void refresh_interface_buffers(real /*time*/) {}

  /// Probe sampling (normalised kernel sums at points): gauge and profile columns.
  virtual ProbeColumns probe_columns() const = 0;
  /// Values of probe_columns() at a point: 1D models use (reach, s), 2D models (x, y).
  virtual std::vector<real> sample(const ProbePoint& point) const = 0;
};

/// What a particle model does in each phase of a step; each reads the driver's context.
struct StepBodies {
  std::function<void(const StepContext&)> neighbours, predict, derive, rates, correct;  ///< derive, rates: both evaluations
};

/// The stage a particle model contributes for `phase`: named "<key>.<phase>", with the fields it
/// reads and writes in the scheme above ("<key>.state", ".state0", ".rates", ".derived",
/// ".order", ".ports" the interface ports the coupler fills; "step" is the driver's context), around the model's body for that phase, which is
/// handed `context` (owned by the driver, read when the stage runs).
StageSpec model_stage(const std::string& key, StepPhase phase, const StepContext& context, const StepBodies& bodies);

/// One whole step at `time` through model.stage(), phase by phase, outside the stage graph
/// (tests, benchmarks).
void run_step(Model& model, real time, real dt);

}  // namespace sphswe::sim

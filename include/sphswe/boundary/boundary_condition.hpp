#pragma once
// What an open boundary imposes, and the boundary state that follows from it and the
// interior (characteristic.hpp). One description serves 1D reach ends and 2D segments.
//   discharge            subcritical inflow, Q(t) >= 0 given (constant or a hydrograph)
//   stage                depth or level given (constant or a stage hydrograph); in or out
// Where the interior flows out supercritically, stage, rating and normal_depth impose nothing
// (both characteristics leave) and the boundary takes the interior state, as free does.
//   rating               outflow Q(level) from a table
//   normal_depth         outflow Q(d) = A R^(2/3) sqrt(S) / n (Manning), S given; weakly
//                        reflective (state()): slow changes follow the rating, faster
//                        waves leave as through an absorbing boundary
//   supercritical_inflow Q(t) and depth given (both characteristics enter)
//   free                 nothing imposed: the interior state is extrapolated (supercritical outflow).
//                        With a relaxation time T > 0 a subcritical free outflow is absorbing:
//                        the incoming invariant R- is held at the interior's R- averaged over T
//                        (exponentially), so waves much shorter than T leave without reflecting
//                        while the mean state follows the interior (a "Riemann" boundary).
//   interface            one side of a 1D-2D interface ([[interface]]): the buffer takes the other
//                        model's state and mass passes through the coupler (couple/port.hpp);
//                        state() is not used for it.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "sphswe/boundary/characteristic.hpp"

namespace sphswe::boundary {

enum class Kind { discharge, stage, rating, normal_depth, supercritical_inflow, free, interface };

/// A piecewise-linear function y(x) from (x, y) points, held constant beyond the ends.
class Table {
 public:
  Table() = default;
  explicit Table(std::vector<std::array<real, 2>> points);  ///< x strictly increasing (InputError otherwise)
  bool empty() const noexcept { return points_.empty(); }
  real operator()(real x) const noexcept;

 private:
  std::vector<std::array<real, 2>> points_;
};

struct BoundaryCondition {
  std::string name;  ///< probes/boundary_<name>.csv
  Kind kind = Kind::free;
  Table discharge;  ///< Q(t), m^3/s into the domain (discharge, supercritical_inflow)
  Table depth;      ///< d(t) above the boundary's bed (stage by depth, supercritical_inflow)
  Table level;      ///< level(t) (stage by level)
  Table rating;     ///< Q(level) leaving (rating)
  real friction_slope = 0;   ///< normal_depth: the energy slope S
  real manning = 0;          ///< normal_depth: Manning n (s/m^(1/3))
  real relaxation_time = 0;  ///< free: averaging time of the incoming invariant (s); 0: extrapolate

  /// What a boundary keeps from step to step: the incoming invariant R- that normal_depth and
  /// an absorbing free outflow hold and let relax (NaN until the first state).
  struct Memory {
    real incoming = std::numeric_limits<real>::quiet_NaN();
  };

  /// The boundary state at `time` from the interior state next to it, `dt` after the last one.
  /// `bed` is the bed elevation at the boundary (levels become depths with it). The relaxed
  /// kinds let R- move towards its target by dt / T of the way:
  ///   normal_depth: the target is the R- the normal-depth rating would impose, T = u / (g S),
  ///     the time friction takes to act, so slow changes see the rating (a long flood leaves as
  ///     normal flow) and faster waves leave as through an absorbing boundary, as they would
  ///     into the channel beyond;
  ///   free with relaxation_time T > 0: the target is the interior's own R- (its running mean).
  State state(real time, real dt, const Section& section, real bed, const State& interior, real g,
              Memory& memory) const;
  /// The quasi-steady state (a relaxed kind fully relaxed: normal_depth is the plain rating).
  State state(real time, const Section& section, real bed, const State& interior, real g) const {
    Memory fresh;
    return state(time, std::numeric_limits<real>::infinity(), section, bed, interior, g, fresh);
  }
  /// True for kinds that only ever let water in (their buffers create particles).
  bool imposes_inflow() const noexcept { return kind == Kind::discharge || kind == Kind::supercritical_inflow; }
  /// True for one side of a 1D-2D interface (its state and mass come through the coupler).
  bool is_interface() const noexcept { return kind == Kind::interface; }
};

}  // namespace sphswe::boundary

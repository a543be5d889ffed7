#pragma once
// One side of a 1D-2D interface, as its model sees it: an open boundary (a reach end or a
// straight 2D edge) whose buffer takes the other model's state and whose water goes to, and
// comes from, the other model (MODEL.md section 4; Chang, Sheu & Chang 2018, after
// Narayanaswamy et al. 2010). The coupler (couple/coupler.hpp) fills `stations` and
// `received`; the model counts `given` and `entered` particle by particle at its line.
//
// Mass: water that crosses out of a model at the line is given (its volume, exactly; a 2D
// giving lane's particle that drifts back inside is given back); the coupler hands the same
// volume to the other side (received), into an account. The giver
// hands over whole particles, a step's worth at a time (a 1D particle is a whole row of 2D
// ones, and a 2D row crosses in one step), but the receiver must let the water in smoothly:
// its buffer is a conveyor (boundary/buffer_lane.hpp) that takes from the account at its own
// flux (area x inward speed), corrected towards an empty account (relaxing over the time the
// flow takes to pass `relaxation_spacings` spacings). The account may run negative by up to
// one of the giver's lumps: the receiver lends what the giver is about to hand over (water at
// the line is in both buffers anyway) rather than hold back a wave front. Exactly what is taken enters, one
// particle per conveyor volume. What is received and has not entered (the account and the
// conveyors' phases: within about a lump either way) is pending and counts, with its sign, as
// the receiver's storage. So the exchange (received - given) of the two sides cancels at
// every step, and the ledger of the whole closes.
#include <algorithm>
#include <vector>

#include "sphswe/couple/characteristic_hand_over.hpp"
#include "sphswe/couple/outgoing_history.hpp"
#include "sphswe/simd/batch.hpp"

namespace sphswe::couple {

/// How slowly a receiving buffer works its account off, in spacings of flow. The account is a
/// sawtooth: a lump (a 1D particle, or a row of 2D ones) lands about once a spacing's travel.
/// Relaxed over 4 spacings, each lump sped the conveyor up by about 25 % and then slowed it, and
/// the water entering 2D at a 1D-2D line swung by 20 % in velocity; the interface's level jumped
/// by up to 1 cm and the coupled uniform channel drifted 1-2 % off the all-1D run. Over 40 the
/// swing is a tenth of that (cases/coupled_uniform/README.md); the slow drift it is there for
/// (the receiver's own flux against what the giver hands over) is still worked off in a minute.
inline constexpr real relaxation_spacings = 40;

/// A giving side's in-transit share of one particle (Port::in_transit): of volume `volume`, its
/// centre `inside` inside the line, `length` long along the flow; within +-volume / 2, so that
/// given + the share grows continuously as the particle crosses (m^3).
inline real in_transit_share(real volume, real inside, real length) noexcept {
  return volume * std::clamp(real(0.5) - inside / length, real(-0.5), real(0.5));
}

/// The other model's state at one distance beyond this side's line.
struct PortState {
  real area = 0;              ///< flow area: the 2D depth integrated across the width (m^2)
  real level = 0;             ///< water-surface level, width-averaged (m)
  real outward_velocity = 0;  ///< mean velocity out of this side's model, discharge / area (m/s)
};

struct Port {
  /// Filled by the coupler twice a step (after predict and after correct, couple/coupler.hpp).
  std::vector<real> beyond;          ///< station distances beyond the line, ascending from 0 (m)
  std::vector<PortState> stations;   ///< the other model's state there
  real received = 0;                 ///< cumulative volume handed over by the coupler (m^3)
  /// Kept by the model.
  real given = 0;          ///< cumulative volume that crossed out at the line, less what drifted back in (m^3)
  real entered = 0;        ///< cumulative volume that entered from the buffer (m^3)
  real fed = 0;            ///< received volume already handed to the conveyors (m^3)
  real buffer_depth = 0;   ///< how deep the buffer reaches beyond the line (m): the stations' extent
  real spacing = 0;        ///< the model's particle spacing at the line (m)
  real lump = 0;     ///< the largest volume given in one step (m^3)
  /// Set by a giving model each step: the volume of its water at the line that has flowed past
  /// it but is not yet counted in `given`, the in_transit_share of each line-nearest particle
  /// (per column in 2D). So given + in_transit grows as the water flows, not a lump at a time
  /// (m^3).
  real in_transit = 0;
  real other_in_transit = 0;  ///< set by the coupler: the other side's in_transit
  real reserve = 0;  ///< set by the coupler: the other side's lump, how far the account may run negative (m^3)

  /// What a receiving buffer takes from the account this step (and marks as fed): its own flux
  /// over the step, `flux_volume` = area x inward speed x `elapsed`, plus (account +
  /// other_in_transit) x elapsed / `relaxation_time`, within [0, account + max(reserve, flux)];
  /// before the giver's first lump (reserve 0), within [0, account + max(flux, other_in_transit)].
  real take(real flux_volume, real elapsed, real relaxation_time) noexcept;
  /// The receiver's relaxation time for `take`: `relaxation_spacings` spacings of flow at its
  /// inward speed.
  real relaxation_time(real inward_speed) const noexcept { return relaxation_spacings * spacing / inward_speed; }

  /// Momentum excess at the line as a head (m; couple/momentum_head.hpp): a 2D side's water
  /// whose velocity varies across the line carries more momentum than a reach's one velocity
  /// does with the same discharge, so the two sides' momentum fluxes (g A^2 / 2B + beta Q^2 / A)
  /// agree when its level stands that much below the reach's. Set by the model (0 for a reach,
  /// which has one velocity, and for a receiving side); the coupler copies it to the other side.
  real momentum_head = 0;
  real other_momentum_head = 0;  ///< set by the coupler: the other side's momentum_head
  /// What at() adds to the other model's level to give this side's equivalent (m).
  real level_offset() const noexcept { return other_momentum_head - momentum_head; }

  /// The state at `distance` beyond the line, linear between stations, constant beyond them;
  /// its level is this side's equivalent (level_offset; the area is the other model's).
  PortState at(real distance) const noexcept;

  /// Set by the model each step (set_hand_over): what its buffer adds to the other model's
  /// state at the line, characteristic_hand_over.hpp.
  HandOverCorrection hand_over;
  /// This side's own water next to the line, step by step (set_hand_over).
  OutgoingHistory outgoing;
  /// hand_over from this side's own water next to the line at `time` (`own`, velocity out of
  /// this side; recorded in `outgoing`) and the other model's state at the line above the bed
  /// `bed` there; none where the other side is dry.
  void set_hand_over(real time, const boundary::State& own, real bed, real g);
  /// The correction for a buffer particle `distance` beyond the line, above the bed `bed`
  /// there: from the own water that has reached it (OutgoingHistory::reached) and the other
  /// model's state where it sits, `there` (= at(distance), which the caller has already taken);
  /// hand_over at the line. None where the other side is dry.
  HandOverCorrection hand_over_at(real distance, const PortState& there, real bed, real g) const noexcept;
  /// The velocity out of this side its buffer takes at the line: the other model's there, moved
  /// by the hand-over.
  real line_velocity() const noexcept { return at(0).outward_velocity + hand_over.outward_velocity; }
  /// Received and not yet entered: part of the receiving model's storage (m^3).
  real pending() const noexcept { return received - entered; }
  /// Net volume the model received at this interface (m^3; negative: it gave).
  real exchange() const noexcept { return received - given; }
};

}  // namespace sphswe::couple

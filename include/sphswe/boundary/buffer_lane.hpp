#pragma once
// How the buffer beyond an open boundary is kept, one lane at a time (a 1D reach end, or one
// column of a 2D edge): where its particles go and which of them enter. The models own the
// particles and the geometry; a lane sees only distances beyond the boundary line.
//   * Inflow lanes (discharge, supercritical_inflow) are conveyors: particles of one fixed
//     volume m0 at spacing m0 / a (a: the lane's flow area, A in 1D, depth x column width in
//     2D), at (k + 1 - phase) spacings beyond the line. The phase advances by the inflow
//     volume of the last step over m0 and one particle enters per whole unit, so exactly one
//     particle enters per m0 of inflow, whatever the flow area does (a particle volume taken
//     from the current area instead let 4 % too much in: cases/uniform_flow_1d).
//   * Other lanes move their particles with the boundary velocity; where it points inwards,
//     or the lane is empty, new particles one spacing apart fill it to its depth.
#include <span>
#include <vector>

#include "sphswe/simd/batch.hpp"

namespace sphswe::boundary {

class Conveyor {
 public:
  /// One step of the conveyor. `beyond`: the lane's particles' distances beyond the line,
  /// ascending (negative: already inside). `area` and `inward_speed`: the boundary state of
  /// this step; `elapsed`: time since the last step; `depth`: how deep the buffer must reach;
  /// `spacing`: the nominal spacing, which with the first flowing area fixes m0.
  struct Plan {
    std::size_t dropped = 0;      ///< the first `dropped` particles leave without entering (a reach's giving interface lane)
    std::size_t entered = 0;      ///< the next `entered` particles enter the domain
    std::size_t kept = 0;         ///< the next `kept` stay, at beyond[k] = positions[k]
    std::vector<real> positions;  ///< distances beyond the line: kept ones, then new ones
  };
  Plan advance(std::span<const real> beyond, real area, real inward_speed, real elapsed, real depth, real spacing);
  /// One step of a conveyor fed by a volume rather than a flux (the receiving side of a 1D-2D
  /// interface, couple/port.hpp): the phase advances by `volume` / m0 and one particle enters
  /// per whole unit, so exactly the fed volume enters (the phase starts at one half, the
  /// lattice's, so the first enters after half a volume); the lane is laid at spacing m0 / area
  /// whether or not anything is fed. Entering particles must carry m0.
  Plan advance_fed(std::span<const real> beyond, real area, real volume, real depth, real spacing);
  /// A lane that starts receiving (it gave the step before, or never received): re-phases it so
  /// that its first particle follows the water's particle nearest the line (`inside` inside it;
  /// infinity: none) one lane spacing behind, as the lane it continues would. Returns the volume
  /// this feeds (negative: withdraws), which the caller counts as fed. Laid at the phase it had
  /// when it last received, the lane's first particle could sit a quarter spacing from the
  /// water's: a flow reversing at a 1D-2D line (a seiche, cases/coupled_seiche) was kicked at
  /// every reversal (0.26 -> 0.51 m/s on the first row; the line's level 2 cm down in a step).
  /// `area` and `spacing` as for advance_fed (the first wet step fixes m0 here). Does nothing
  /// while it receives, or where the lane is dry.
  real start_receiving(real inside, real area, real spacing);
  /// The lane gives (or its boundary is not a receiving one this step): the next advance_fed
  /// starts receiving anew.
  void stop_receiving() noexcept { receiving_ = false; }
  /// Fed volume not yet entered, in units of m0 (advance_fed).
  real pending() const noexcept { return fed_phase_; }
  /// The volume of the particles it creates (m^3; 0 before the first step).
  real particle_volume() const noexcept { return volume_; }

 private:
  void fix_particle_volume(real area, real spacing);  ///< m0 = area x spacing, once, at the first wet step
  real volume_ = 0, phase_ = 0.5, flux_ = 0;
  real fed_phase_ = 0.5;  ///< advance_fed: fed volume not yet entered, over m0 (a lattice starts half a spacing out)
  real fed_unplaced_ = 0;  ///< advance_fed: volume fed while the buffer had never been wet (no m0 yet)
  bool receiving_ = false;  ///< advance_fed ran last step (start_receiving re-phases only a new start)
};

/// The giving side of a reach's interface (couple/port.hpp): its lane's particles (distances
/// `beyond`, ascending; volumes `volume`) re-laid outwards from the nearest one outside at
/// spacing volume / `area`, the other model's density there. They carry the other model's
/// velocity, which before a wave front arrives there is still the old one (at rest): moved with
/// it they would stand in the way of the water that crosses, a wall for a step. Those that drifted
/// back inside are dropped (they are the other model's water: nothing enters a giving lane);
/// those within `depth` are kept, and new ones one `spacing` apart fill the lane beyond them.
Conveyor::Plan relay_giving_lane(std::span<const real> beyond, std::span<const real> volume, real area, real depth,
                                 real spacing);

/// When new particles fill a lane, one spacing apart from beyond its outermost kept one out to
/// its depth: always, or only when nothing is kept.
enum class Refill { always, when_empty };
/// A lane whose particles move on with the boundary state and stay where they moved: those back
/// inside the line enter, those within `depth` are kept, the rest leave, and new ones fill it
/// (`refill`). A `depth` below 0 is a dry lane: nothing is kept or filled. Stage, rating and
/// free ends keep their lanes this way (filled always where the boundary velocity points
/// inwards, else only when empty), and so does a 2D giving interface (filled always): its lane
/// continues the water's own arrangement, the particles that crossed moving on with the reach's
/// state (the characteristic hand-over gives a bore the bore's velocity there, so the lane is no
/// wall). One that drifts back inside there re-enters as the water it was, given back to the
/// reach (couple/port.hpp). Dropped instead, as the reach's water it had become, it left a hole
/// of a spacing at the line where a flow turned: the water beside it was drawn in at up to
/// 0.5 m/s, and the column's buffers, which keep their water's spread of velocity, followed it
/// (cases/coupled_seiche/README.md). Re-laid in columns at the reach's density
/// instead (relay_giving_lane, as a reach's giving lane still is), a lane whose water had been
/// sheared or compressed into another arrangement (a bore's 0.46 x 0.38 m lattice against
/// columns of 0.34 x 0.5 m) met the water with a different pattern of neighbours, and the
/// water's pressure sums drew it out: the coupled dam break stood 12 mm (1.6 %) low before its
/// 2D -> 1D line, the bend 0.5-0.9 mm (1-1.5 %) (cases/coupled_dambreak/README.md). A reach's
/// lane kept this way instead was worse (the dam break's 1D -> 2D reflection 4.5 -> 8.4 %): a
/// row has no arrangement to mismatch.
Conveyor::Plan keep_lane(std::span<const real> beyond, real depth, real spacing, Refill refill);

/// Distances beyond the line of the particles that fill a non-conveyor lane to `depth`, one
/// `spacing` apart from its outermost particle (`outermost` < 0: an empty lane, from half a
/// spacing).
std::vector<real> buffer_fill(real outermost, real spacing, real depth);

}  // namespace sphswe::boundary

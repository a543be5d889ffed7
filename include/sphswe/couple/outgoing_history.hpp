#pragma once
// This side's water next to an interface line over the last seconds, so that a buffer particle
// beyond the line can take its hand-over correction (couple/characteristic_hand_over.hpp) from
// the outgoing invariant that has reached it, rather than the one leaving the line now. The
// outgoing characteristic runs out at u_out + c: a particle a distance s beyond the line sees
// what left the line s / (u_out + c) ago. With one correction for the whole buffer, taken at
// the line, a bore's front showed over every buffer particle at once, as fast deep water
// ahead of the front, and the water before the line ran into it (cases/coupled_dambreak/README.md,
// the 1D -> 2D wavelet).
#include <deque>

#include "sphswe/boundary/characteristic.hpp"

namespace sphswe::couple {

class OutgoingHistory {
 public:
  /// How far back the records go (s): a buffer of a few metres at an outgoing speed above
  /// 1 m/s needs a few seconds; an older state is read as the oldest kept.
  static constexpr real seconds = 10;

  /// Records this side's water next to the line at `time` (depth, velocity out of this side);
  /// it replaces any record at that time or later (a step taken again).
  void record(real time, const boundary::State& own);
  bool empty() const noexcept { return records_.empty(); }
  /// The state at `time`: linear between records, the oldest before them, the newest after.
  boundary::State at(real time) const noexcept;
  /// The state that has reached `distance` beyond the line by the newest record's time: the
  /// state of distance / (u_out + c) before it, with the newest state's outgoing speed (a wide
  /// rectangle's c = sqrt(g d), as the hand-over's). The newest where distance <= 0 or where
  /// nothing leaves this side (u_out + c <= 0).
  boundary::State reached(real distance, real g) const noexcept;

 private:
  struct Record {
    real time;
    boundary::State state;
  };
  std::deque<Record> records_;
};

}  // namespace sphswe::couple

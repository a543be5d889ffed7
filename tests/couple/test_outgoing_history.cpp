// couple/outgoing_history.hpp: the own water next to the line over time, and the state that
// has reached a buffer particle beyond the line; Port::hand_over_at, which corrects each buffer
// particle from it.
#include <doctest/doctest.h>

#include <cmath>

#include "sphswe/couple/outgoing_history.hpp"
#include "sphswe/couple/port.hpp"

using namespace sphswe;

namespace {
constexpr real g = 9.81;
}

TEST_CASE("OutgoingHistory::at interpolates between records and holds the ends") {
  couple::OutgoingHistory history;
  CHECK(history.empty());
  CHECK(history.at(1).depth == 0);  // nothing recorded: dry
  history.record(1.0, {0.5, 0.0});
  history.record(2.0, {0.7, 0.9});
  CHECK(history.at(1.5).depth == doctest::Approx(0.6));
  CHECK(history.at(1.5).normal_velocity == doctest::Approx(0.45));
  CHECK(history.at(0.0).depth == 0.5);
  CHECK(history.at(9.0).depth == 0.7);
  history.record(2.0, {0.8, 1.0});  // the same time again: replaced
  CHECK(history.at(2.0).depth == 0.8);
  CHECK(history.at(1.5).depth == doctest::Approx(0.65));
  history.record(3.0, {0.9, 1.0});
  history.record(1.5, {0.6, 0.5});  // earlier than the last two: both replaced, still in order
  CHECK(history.at(1.25).depth == doctest::Approx(0.55));
  CHECK(history.at(9.0).depth == doctest::Approx(0.6));
}

TEST_CASE("OutgoingHistory keeps its horizon and one record beyond it") {
  couple::OutgoingHistory history;
  for (int k = 0; k <= 300; ++k) history.record(0.1 * k, {0.5 + 0.001 * k, 0.0});
  // At t = 30 s the records from 20 s on are kept, and the one before them.
  const real t = 30 - couple::OutgoingHistory::seconds;
  CHECK(history.at(t).depth == doctest::Approx(0.5 + 0.001 * 200));
  CHECK(history.at(t - 0.1).depth == doctest::Approx(0.5 + 0.001 * 199));
  CHECK(history.at(0).depth == doctest::Approx(0.5 + 0.001 * 199));  // older: the oldest kept
}

TEST_CASE("OutgoingHistory::reached: what left the line distance / (u_out + c) ago") {
  // A bore reached the line at t = 10 s: rest (0.5 m) before, the middle state after.
  const real h_m = 0.7269, u_m = 0.9234;
  couple::OutgoingHistory history;
  for (int k = 0; k <= 110; ++k) {
    const real t = 0.1 * k;
    history.record(t, t < 10 ? boundary::State{0.5, 0} : boundary::State{h_m, u_m});
  }
  const real speed = u_m + std::sqrt(g * h_m);  // the newest state's outgoing speed
  // A particle 1 m beyond the line sees the bore once it has had time to get there.
  CHECK(history.reached(0.5 * speed, g).depth == doctest::Approx(h_m));   // left at 10.5 s
  CHECK(history.reached(1.5 * speed, g).depth == doctest::Approx(0.5));   // left at 9.5 s
  CHECK(history.reached(0, g).depth == doctest::Approx(h_m));             // at the line: now
  CHECK(history.reached(-1, g).depth == doctest::Approx(h_m));            // inside: now
  // Nothing leaves this side (an inflow at or above critical): the newest state.
  couple::OutgoingHistory inflow;
  inflow.record(0, {1.0, -4.0});
  inflow.record(1, {1.0, -3.5});
  CHECK(inflow.reached(2, g).normal_velocity == doctest::Approx(-3.5));
}

TEST_CASE("Port::hand_over_at: the line's correction at the line, none in steady uniform flow") {
  couple::Port port;
  port.beyond = {0, 1, 2, 3};
  // The other model at rest at 0.5 m over a flat bed (level 0.5, area 5 for a 10 m width).
  port.stations.assign(4, couple::PortState{5, 0.5, 0});
  for (int k = 0; k < 30; ++k) port.set_hand_over(0.1 * k, {0.5, 0}, 0, g);
  CHECK(port.hand_over_at(2, port.at(2), 0, g).level == doctest::Approx(0));
  CHECK(port.hand_over_at(2, port.at(2), 0, g).outward_velocity == doctest::Approx(0));
  // A bore reaches this side's water next to the line at t = 3 s.
  const real h_m = 0.7269, u_m = 0.9234;
  port.set_hand_over(3.0, {h_m, u_m}, 0, g);
  const couple::HandOverCorrection line = port.hand_over, at_line = port.hand_over_at(0, port.at(0), 0, g);
  CHECK(at_line.level == doctest::Approx(line.level));
  CHECK(at_line.outward_velocity == doctest::Approx(line.outward_velocity));
  CHECK(line.level > 0.2);  // the buffer at the line takes the bore (test_characteristic_hand_over)
  // 2 m beyond, the bore has not got there yet: no correction, the other model's rest.
  CHECK(port.hand_over_at(2, port.at(2), 0, g).level == doctest::Approx(0));
  // The bed where the particle sits counts: a buffer on a bed 0.1 m higher under the same
  // level is shallower, and the state that has reached it (rest at 0.5 m) deeper than it.
  CHECK(port.hand_over_at(2, port.at(2), 0.1, g).level > 0);
}

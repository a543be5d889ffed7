// couple/port.hpp and the interface lanes of boundary/buffer_lane.hpp: interpolation of the
// other model's state, the account a receiving buffer takes from, the volume-fed conveyor
// and the giving lane's re-laying.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sphswe/boundary/buffer_lane.hpp"
#include "sphswe/couple/port.hpp"

using namespace sphswe;

TEST_CASE("Port::at interpolates the stations and holds the end values") {
  couple::Port port;
  CHECK(port.at(1).area == 0);  // no stations yet: dry
  port.beyond = {0, 1, 2};
  port.stations = {{10, 1, 1}, {12, 2, 3}, {14, 3, 5}};
  const couple::PortState mid = port.at(1.5);
  CHECK(mid.area == doctest::Approx(13));
  CHECK(mid.level == doctest::Approx(2.5));
  CHECK(mid.outward_velocity == doctest::Approx(4));
  CHECK(port.at(-1).area == 10);
  CHECK(port.at(7).area == 14);
}

TEST_CASE("Port::take: the flux, corrected towards an empty account, never beyond the loan") {
  couple::Port port;
  port.received = 10;  // one lump handed over
  port.reserve = 10;
  // A relaxation time of 4 steps: the flux plus a quarter of the account.
  CHECK(port.take(1, 1, 4) == doctest::Approx(1 + 10.0 / 4));
  CHECK(port.fed == doctest::Approx(3.5));
  // Nothing more arrives: the account runs negative, at most by the reserve.
  real taken = 0;
  for (int k = 0; k < 100; ++k) taken += port.take(1, 1, 4);
  CHECK(port.received - port.fed >= doctest::Approx(-10));
  CHECK(port.received - port.fed <= 0);
  CHECK(taken > 0);
  CHECK(port.take(-5, 1, 4) == 0);  // an outflowing state takes nothing
  // Exchange and pending follow received, given and entered.
  port.given = 4;
  port.entered = 7;
  CHECK(port.exchange() == doctest::Approx(6));
  CHECK(port.pending() == doctest::Approx(3));
}

namespace {

/// A giver handing over particles of volume 10 every 10 steps (a steady flux of 1 per step) to a
/// receiver whose own flux estimate is exactly 1 per step, relaxing over 40 steps; with or
/// without the giver's in-transit volume (the share of its next particle already past the line,
/// m (1/2 - inside / length)). Over steps 500-1000: the largest departure of a step's take from
/// the flux, and the volume taken in all against the volume given.
struct Takes {
  double swing = 0, balance = 0;
};

Takes lumpy_giver(bool with_in_transit) {
  couple::Port port;
  const double lump = 10;
  port.reserve = lump;
  Takes t;
  double given = 0, taken = 0;
  for (int k = 0; k < 1000; ++k) {
    if (k % 10 == 5) given += lump;  // the next particle's centre crosses
    // The next particle's centre, in volume inside the line: 10 just after a crossing, then 9, ..., 1.
    const double inside = (15 - k % 10) % 10 == 0 ? lump : static_cast<double>((15 - k % 10) % 10);
    port.received = given;
    port.other_in_transit = with_in_transit ? lump * std::clamp(0.5 - inside / lump, -0.5, 0.5) : 0;
    const double take = port.take(1, 1, 40);
    taken += take;
    if (k >= 500) t.swing = std::max(t.swing, std::abs(take - 1));
  }
  t.balance = taken - given;
  return t;
}

}  // namespace

TEST_CASE("Port::take: before the giver's first lump the receiver may take the giver's water already past the line") {
  // A gentle wave at a line with water at rest beyond: the giver's nearest particle (10 m^3)
  // a quarter of its length past its lattice place, nothing handed over yet.
  couple::Port port;
  port.other_in_transit = 2.5;
  real taken = 0;
  for (int k = 0; k < 50; ++k) taken += port.take(0.1, 1, 1e6);
  // Its own flux, 0.1 a step, up to the share past the line: not one step's flux in all (the
  // receiver shut until the first whole particle crossed).
  CHECK(taken == doctest::Approx(2.5));
  // Once the giver has handed over a lump, the loan is a lump.
  port.received = 10;
  port.reserve = 10;
  port.other_in_transit = 0;
  for (int k = 0; k < 500; ++k) taken += port.take(0.1, 1, 1e6);
  CHECK(port.received - port.fed == doctest::Approx(-10));
}

TEST_CASE("Port::take: a giver's in-transit volume takes the lumps' sawtooth out of the correction") {
  const Takes lumpy = lumpy_giver(false), smooth = lumpy_giver(true);
  MESSAGE("take against a steady flux of 1 per step, lumps of 10 every 10 steps: swing " << lumpy.swing
          << " on the account alone, " << smooth.swing << " with the in-transit volume; taken - given "
          << lumpy.balance << " / " << smooth.balance);
  CHECK(lumpy.swing > 0.05);  // the account's sawtooth, +-5 over 40 steps: about 0.12
  CHECK(smooth.swing < 0.1 * lumpy.swing);
  CHECK(std::abs(smooth.balance) <= 10);  // what is taken follows what is given, within a lump
}

TEST_CASE("Conveyor::advance_fed lets in exactly the fed volume, one particle per m0") {
  boundary::Conveyor conveyor;
  const real area = 2, spacing = 0.5, depth = 2;  // m0 = 1
  std::vector<real> lane;
  std::size_t entered = 0;
  real fed = 0;
  for (int step = 0; step < 50; ++step) {
    const real volume = 0.37;
    fed += volume;
    const boundary::Conveyor::Plan plan = conveyor.advance_fed(lane, area, volume, depth, spacing);
    entered += plan.entered;
    lane.assign(plan.positions.begin(), plan.positions.end());
    for (real b : lane) CHECK(b >= 0);
  }
  CHECK(conveyor.particle_volume() == doctest::Approx(1));
  // The phase started at one half: entered = fed + 1/2 - pending, with pending in [0, 1).
  CHECK(static_cast<real>(entered) == doctest::Approx(fed + 0.5 - conveyor.pending()));
  CHECK(conveyor.pending() >= 0);
  CHECK(conveyor.pending() < 1);
  // Nothing fed: nothing enters, even if the lane drifted over the line.
  std::vector<real> drifted = lane;
  drifted[0] = -0.1;
  CHECK(conveyor.advance_fed(drifted, area, 0, depth, spacing).entered == 0);
}

TEST_CASE("relay_giving_lane: the other model's density from the nearest particle out") {
  const std::vector<real> beyond{0.2, 0.25, 3.0};
  const std::vector<real> volume{1, 1, 1};
  const boundary::Conveyor::Plan lane = boundary::relay_giving_lane(beyond, volume, 2, 1.5, 0.5);
  REQUIRE(lane.kept == 3);
  CHECK(lane.positions[0] == doctest::Approx(0.2));
  CHECK(lane.positions[1] == doctest::Approx(0.7));
  CHECK(lane.positions[2] == doctest::Approx(1.2));
  // Filled beyond the last one, a spacing apart, to the depth.
  REQUIRE(lane.positions.size() == 3);
  const boundary::Conveyor::Plan dry = boundary::relay_giving_lane(beyond, volume, 0, 1.5, 0.5);
  CHECK(dry.positions.empty());
}

TEST_CASE("keep_lane, as a giving 2D lane: the crossed water keeps its places, the lane is filled beyond it") {
  // Two drifted back inside (they re-enter, given back), three within the depth (kept where they
  // are), one beyond.
  const std::vector<real> beyond{-0.3, -0.01, 0.05, 0.4, 0.62, 1.7};
  const auto giving = [](std::span<const real> b, real depth, real spacing) {
    return boundary::keep_lane(b, depth, spacing, boundary::Refill::always);
  };
  const boundary::Conveyor::Plan lane = giving(beyond, 1.5, 0.5);
  CHECK(lane.dropped == 0);
  CHECK(lane.entered == 2);  // dropped, they left a hole at the line where the flow turned
  REQUIRE(lane.kept == 3);
  CHECK(lane.positions[0] == 0.05);
  CHECK(lane.positions[1] == 0.4);
  CHECK(lane.positions[2] == 0.62);
  // New ones a spacing apart beyond the outermost kept, up to the depth: 1.12 only.
  REQUIRE(lane.positions.size() == 4);
  CHECK(lane.positions[3] == doctest::Approx(1.12));
  // An empty lane is laid from half a spacing out.
  const boundary::Conveyor::Plan empty = giving(std::vector<real>{}, 1.5, 0.5);
  REQUIRE(empty.positions.size() == 3);
  CHECK(empty.positions[0] == doctest::Approx(0.25));
  CHECK(empty.positions[2] == doctest::Approx(1.25));
}

TEST_CASE("Conveyor::start_receiving: a lane that starts receiving follows the water's row one lane spacing behind") {
  // m0 = area x spacing = 2 x 0.5 = 1: lane spacing 0.5. The water's particle nearest the line
  // 0.15 inside: the lane's first particle 0.35 beyond (its phase 0.3), not at the phase it
  // had (0.5 at the start, 0.25 beyond here: 0.4 from the water, where the lattice has 0.5).
  boundary::Conveyor conveyor;
  const real fed = conveyor.start_receiving(0.15, 2, 0.5);
  CHECK(fed == doctest::Approx((0.3 - 0.5) * 1));  // re-phasing is feeding: the caller counts it
  const boundary::Conveyor::Plan plan = conveyor.advance_fed({}, 2, 0, 1.2, 0.5);
  REQUIRE(!plan.positions.empty());
  CHECK(plan.positions[0] == doctest::Approx(0.35));
  // While it receives it is left alone; after a giving step it re-phases again.
  CHECK(conveyor.start_receiving(0.45, 2, 0.5) == 0);
  conveyor.stop_receiving();
  CHECK(conveyor.start_receiving(0.45, 2, 0.5) == doctest::Approx(0.9 - 0.3));
  // No water near the line (infinity): the phase stays.
  conveyor.stop_receiving();
  CHECK(conveyor.start_receiving(std::numeric_limits<real>::infinity(), 2, 0.5) == 0);
}

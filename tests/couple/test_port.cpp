// couple/port.hpp and the interface lanes of boundary/buffer_lane.hpp: interpolation of the
// other model's state, the account a receiving buffer takes from, the volume-fed conveyor
// and the giving lane's re-laying.
#include <doctest/doctest.h>

#include <cmath>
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
  // Two drifted back inside (dropped), three within the depth (kept where they are), one beyond.
  const std::vector<real> beyond{-0.3, -0.01, 0.05, 0.4, 0.62, 1.7};
  const auto giving = [](std::span<const real> b, real depth, real spacing) {
    return boundary::keep_lane(b, depth, spacing, boundary::BackInside::dropped, boundary::Refill::always);
  };
  const boundary::Conveyor::Plan lane = giving(beyond, 1.5, 0.5);
  CHECK(lane.dropped == 2);
  CHECK(lane.entered == 0);  // nothing enters from a giving lane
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

// couple/characteristic_hand_over.hpp: the buffer's correction towards the state where the two
// sides' Riemann invariants meet.
#include <doctest/doctest.h>

#include <cmath>

#include "sphswe/couple/characteristic_hand_over.hpp"

using namespace sphswe;

namespace {
constexpr real g = 9.81;
}

TEST_CASE("the same state on both sides: no correction") {
  const auto c = couple::characteristic_correction({0.9689, 1.032}, {0.9689, 1.032}, g);
  CHECK(std::abs(c.level) < 1e-14);  // round-off of sqrt and square
  CHECK(std::abs(c.outward_velocity) < 1e-14);
}

TEST_CASE("a bore at the line, the other side still at rest: the buffer takes the bore's state") {
  // Stoker's middle state for 1 m | 0.5 m (cases/coupled_dambreak): h_m = 0.7269 m behind the
  // bore, moving out of this side at u_m; the other side still at rest at 0.5 m.
  const real h_m = 0.7269, u_m = 2 * (std::sqrt(g * 1.0) - std::sqrt(g * h_m));
  const auto c = couple::characteristic_correction({h_m, u_m}, {0.5, 0}, g);
  const real depth = 0.5 + c.level, velocity = 0 + c.outward_velocity;
  MESSAGE("corrected state " << depth << " m, " << velocity << " m/s; the bore's " << h_m << " m, " << u_m << " m/s");
  // Both invariants are kept: the outgoing one of this side, the incoming one of the other.
  CHECK(velocity + 2 * std::sqrt(g * depth) == doctest::Approx(u_m + 2 * std::sqrt(g * h_m)).epsilon(1e-12));
  CHECK(velocity - 2 * std::sqrt(g * depth) == doctest::Approx(0 - 2 * std::sqrt(g * 0.5)).epsilon(1e-12));
  // The two-rarefaction estimate of a bore's middle state: for this bore the depth within 0.3 %
  // and the velocity within 1 % of the bore's own, so the buffer carries the bore on as if the
  // line were not there (the uncorrected buffer would hold the other side's 0.5 m at rest).
  CHECK(depth == doctest::Approx(h_m).epsilon(3e-3));
  CHECK(velocity == doctest::Approx(u_m).epsilon(1e-2));
}

TEST_CASE("no correction where either side is dry or not subcritical") {
  CHECK(couple::characteristic_correction({0, 0}, {1, 0}, g).level == 0);
  CHECK(couple::characteristic_correction({1, 0}, {0, 0}, g).level == 0);
  const real c1 = std::sqrt(g * 1.0);
  CHECK(couple::characteristic_correction({1, 1.5 * c1}, {1, 0}, g).level == 0);   // supercritical outflow
  CHECK(couple::characteristic_correction({1, 0}, {1, -1.5 * c1}, g).level == 0);  // supercritical inflow
}

// The 1D model as a unit: Manning friction against its closed-form decay, particle placement
// (equal volume and uniform layouts carry the initial volume), and the rest switch.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "sphswe/swe1d/reach_model.hpp"

using namespace sphswe;

namespace {

std::unique_ptr<swe1d::ReachModel> uniform_channel(real length, real width, real depth, real velocity, real manning,
                                                   real spacing, bool equal_mass) {
  std::vector<swe1d::StationSeries::Station> stations{{0.0, swe1d::CrossSection::rectangular(width), 0.0}};
  auto reach = std::make_shared<swe1d::Reach>("channel", std::vector<std::array<real, 2>>{{0, 0}, {length, 0}},
                                              swe1d::StationSeries(stations, 4 * depth), std::vector<swe1d::BedFeature>{});
  swe1d::ReachSetup setup;
  setup.reach = reach;
  setup.spacing = spacing;
  setup.equal_mass = equal_mass;
  setup.manning = manning;
  swe1d::InitialPiece water;
  water.to = length;
  water.depth = depth;
  water.velocity = velocity;
  setup.initial = {water};
  return std::make_unique<swe1d::ReachModel>(std::vector<swe1d::ReachSetup>{setup}, swe1d::Solver1DConfig{});
}

}  // namespace

TEST_CASE("Manning friction decays a uniform flow as u0 / (1 + k u0 t)") {
  // Wide channel, 1 m deep, 1 m/s, n = 0.03: du/dt = -g n^2 u|u| / R^(4/3). Away from the
  // walls (waves from them need ~150 s to reach the middle) the flow stays uniform.
  const real width = 100, depth = 1, u0 = 1, n = 0.03;
  auto model = uniform_channel(1000, width, depth, u0, n, 1.0, false);
  model->initialise();
  real t = 0;
  while (t < 20 - 1e-12) {
    const real dt = std::min(model->stable_dt(0.8), 20 - t);
    model->step(dt);
    t += dt;
  }
  const auto& store = model->store();
  const auto& f = model->fields();
  const real radius = width * depth / (width + 2 * depth);
  const real k = 9.81 * n * n / std::pow(radius, 4.0 / 3.0);
  const real exact = u0 / (1 + k * u0 * t);
  real worst = 0;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < store.size(); ++i) {
    const real s = store.data(f.s)[i];
    if (s < 300 || s > 700) continue;
    worst = std::max(worst, std::abs(store.data(f.u)[i] - exact) / exact);
    ++checked;
  }
  std::printf("friction: u after %.0f s = %.5f m/s exact; worst relative error over %zu particles %.2e\n", t, exact,
              checked, worst);
  CHECK(checked > 100);
  CHECK(worst < 2e-3);
}

TEST_CASE("particle placement carries the initial volume in both layouts") {
  for (bool equal_mass : {true, false}) {
    auto model = uniform_channel(100, 2, 1.5, 0, 0, 0.5, equal_mass);
    const real volume = model->stored_volume();
    std::printf("layout %s: %zu particles, volume %.12f m^3 (exact 300)\n", equal_mass ? "equal_mass" : "uniform",
                model->store().size(), volume);
    CHECK(volume == doctest::Approx(300.0).epsilon(1e-9));
    CHECK(model->store().size() == 200);
  }
}

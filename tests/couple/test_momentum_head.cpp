// couple/momentum_head.hpp: a skewed outflow's momentum excess over a reach's one velocity, as a
// head, and that a level that much below the reach's makes the two momentum fluxes agree.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sphswe/couple/momentum_head.hpp"

using namespace sphswe;

namespace {
constexpr real g = 9.81;
}

TEST_CASE("one velocity across the line: no excess") {
  const std::vector<real> d{0.3, 0.3, 0.31}, u{0.6, 0.6, 0.6};
  CHECK(std::abs(couple::momentum_head(d, u, g)) < 1e-15);
  CHECK(couple::momentum_head(std::vector<real>{}, std::vector<real>{}, g) == 0);
  CHECK(couple::momentum_head(std::vector<real>{0.3, 0.3}, std::vector<real>{0, 0}, g) == 0);
}

TEST_CASE("equal depths: the velocity's variance over g (1 - beta Fr^2)") {
  const std::vector<real> d{0.3, 0.3}, u{0.3, 0.9};  // mean 0.6, variance 0.09, mean square 0.45
  CHECK(couple::momentum_head(d, u, g) == doctest::Approx(0.09 / (g * (1 - 0.45 / (g * 0.3)))).epsilon(1e-12));
  // Near critical the linearisation fails: none.
  CHECK(couple::momentum_head(d, std::vector<real>{1.4, 2.0}, g) == 0);  // beta Fr^2 = 2.98 / 2.94
}

TEST_CASE("a skewed 2D outflow standing the head below the reach: the momentum fluxes agree") {
  // Thirty columns across a 0.914 m line, the junction's outflow: 0.40 m/s at one wall to 0.75 m/s
  // at the other, linear; discharge 0.17 m^3/s. The reach beyond: depth 0.298 m, one velocity.
  const real width = 0.914, d_reach = 0.298, discharge = 0.17;
  const std::size_t n = 30;
  const real w = width / static_cast<real>(n);
  std::vector<real> shape(n);
  real shape_sum = 0;
  for (std::size_t k = 0; k < n; ++k) shape_sum += shape[k] = 0.40 + 0.35 * (static_cast<real>(k) + 0.5) / static_cast<real>(n);
  auto flux_2d = [&](real depth) {  // sum over columns of w (d u^2 + g d^2 / 2), at the discharge
    const real scale = discharge / (w * depth * shape_sum);
    real f = 0;
    for (real s : shape) f += w * (depth * (scale * s) * (scale * s) + 0.5 * g * depth * depth);
    return f;
  };
  const real a_reach = width * d_reach;
  const real flux_reach = discharge * discharge / a_reach + 0.5 * g * width * d_reach * d_reach;
  // The head at the reach's depth (the columns' velocities scaled to the discharge).
  const real scale = discharge / (w * d_reach * shape_sum);
  std::vector<real> d(n, d_reach), u(n);
  for (std::size_t k = 0; k < n; ++k) u[k] = scale * shape[k];
  const real head = couple::momentum_head(d, u, g);
  const real level_match = std::abs(flux_2d(d_reach) - flux_reach) / flux_reach;
  const real head_match = std::abs(flux_2d(d_reach - head) - flux_reach) / flux_reach;
  std::printf("momentum head %.3f mm (beta - 1 = %.4f); 2D vs reach momentum flux: %.2e apart at the reach's level, "
              "%.2e with the 2D side the head below it\n",
              1e3 * head, head * g / ((discharge / a_reach) * (discharge / a_reach)), level_match, head_match);
  CHECK(head > 0.5e-3);  // about a millimetre: not negligible against the 1 % (3 mm) the junction is held to
  CHECK(head_match < 0.01 * level_match);  // second order in the head is left
}

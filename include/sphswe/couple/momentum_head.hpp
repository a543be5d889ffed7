#pragma once
// How far a 2D side's level at a line stands below a reach's that carries the same discharge
// and momentum flux on. Across a 2D -> 1D line the momentum flux g A^2 / 2B + beta Q^2 / A is
// what carries on (beta: Boussinesq's momentum coefficient, Chow, Open-Channel Hydraulics, 1959,
// section 2-8; a reach has one velocity, beta = 1), not the level: where the 2D outflow is skewed
// (junction90: 0.40 to 0.75 m/s across the line, beta = 1.06) the reach's level stands above the
// 2D side's, as the 2D flume's own level recovers downstream while its velocity evens out
// (cases/junction90/README.md). Linearised in the difference:
//   head = (beta - 1) U^2 / (g (1 - beta Fr^2)),  (beta - 1) U^2 = sum d u^2 / sum d - U^2,
// U = sum d u / sum d, Fr^2 = U^2 / (g mean d), over the columns of the line (equal widths).
// couple/port.hpp carries it to both sides' buffers.
#include <algorithm>
#include <cstddef>
#include <span>

#include "sphswe/simd/batch.hpp"

namespace sphswe::couple {

/// depth[k], outward velocity[k] of the wet columns; 0 for none, water at rest, or a flow
/// near critical (beta Fr^2 above 0.9, where the linearisation fails; a reach is subcritical
/// at an interface anyway).
inline real momentum_head(std::span<const real> depth, std::span<const real> velocity, real g) noexcept {
  real area = 0, discharge = 0, momentum = 0;
  for (std::size_t k = 0; k < depth.size(); ++k) {
    area += depth[k];
    discharge += depth[k] * velocity[k];
    momentum += depth[k] * velocity[k] * velocity[k];
  }
  if (!(area > 0)) return 0;
  const real mean = discharge / area, mean_square = momentum / area;
  const real beta_froude2 = mean_square / (g * area / static_cast<real>(depth.size()));  // beta Fr^2
  if (!(beta_froude2 < 0.9)) return 0;
  return std::max(mean_square - mean * mean, real(0)) / (g * (1 - beta_froude2));
}

}  // namespace sphswe::couple

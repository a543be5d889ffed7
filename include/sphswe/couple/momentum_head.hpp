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

/// The sums over a line's wet columns (equal widths) the head is worked out from.
struct SectionMomentum {
  real depth = 0, discharge = 0, momentum = 0;  ///< sums of d, d u and d u^2 (u: velocity out of the line)
  std::size_t columns = 0;                      ///< wet columns added

  void add(real d, real u) noexcept {
    depth += d;
    discharge += d * u;
    momentum += d * u * u;
    ++columns;
  }
  /// The head; 0 for no water, water at rest, or a flow near critical (beta Fr^2 above 0.9,
  /// where the linearisation fails; a reach is subcritical at an interface anyway).
  real head(real g) const noexcept {
    if (!(depth > 0)) return 0;
    const real mean = discharge / depth, mean_square = momentum / depth;
    const real beta_froude2 = mean_square / (g * depth / static_cast<real>(columns));  // beta Fr^2
    if (!(beta_froude2 < 0.9)) return 0;
    return std::max(mean_square - mean * mean, real(0)) / (g * (1 - beta_froude2));
  }
};

/// The head of wet columns with depth[k] and outward velocity[k].
inline real momentum_head(std::span<const real> depth, std::span<const real> velocity, real g) noexcept {
  SectionMomentum section;
  for (std::size_t k = 0; k < depth.size(); ++k) section.add(depth[k], velocity[k]);
  return section.head(g);
}

}  // namespace sphswe::couple

#pragma once
// The scalar gradient renormalisation of a particle inside a regular lattice of its own spacing:
//   lbar = -(1/D) sum_j V_j F(r_ij, h) r_ij^2   over the lattice (D = 1: a row, D = 2: a square
// lattice), with h = h_factor dx. It is 1 in the continuum limit and off by a few per cent at the
// engine's h = 1.3 dx (1D 0.963, 2D 0.974). Particles that continue a fluid's lattice but have
// no moments of their own (dummy walls, open-boundary and interface buffers) carry its inverse,
// so that a fluid particle's pair factor 1 / lbar_ij is the same towards them as towards the
// water (cases/channel_2d/README.md: with 1 instead, the pressure regulariser jolted every
// particle entering from a buffer). The 2D model uses it; in the 1D model only a giving
// interface's buffer does (a row re-laid every step; cases/coupled_uniform/README.md), the
// other buffers keep their own sums (on all of them the coupled junction's stage outlet stood
// 8 mm above the tailwater, and on a receiving interface its 2D -> 1D level step grew).
#include <algorithm>
#include <cmath>

#include "sphswe/sph/wendland_kernel.hpp"

namespace sphswe {

/// lbar of a lattice particle (see header), bounded like the models bound their own: [0.8, 1.25].
template <int Dim>
real lattice_lbar(real h_factor) {
  const real inv_h = 1 / h_factor;
  const int reach = static_cast<int>(std::ceil(WendlandC2<Dim>::support * h_factor));
  real lbar = 0;
  for (int a = -reach; a <= reach; ++a) {
    if constexpr (Dim == 1) {
      if (a != 0) lbar -= WendlandC2<1>::gradient_factor(real(std::abs(a)), inv_h) * real(a * a);
    } else {
      for (int b = -reach; b <= reach; ++b) {
        const real r2 = real(a * a + b * b);
        if (r2 > 0) lbar -= WendlandC2<2>::gradient_factor(std::sqrt(r2), inv_h) * r2;
      }
    }
  }
  return std::clamp(lbar / Dim, real(0.8), real(1.25));
}

}  // namespace sphswe

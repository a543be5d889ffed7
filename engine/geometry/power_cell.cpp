#include "sphswe/geometry/power_cell.hpp"

#include <algorithm>
#include <cmath>

namespace sphswe::geometry {

PowerCell::PowerCell(real reach) noexcept : reach_(reach), farthest2_(2 * reach * reach) {
  auto &x = x_[0], &y = y_[0];
  x[0] = -reach, y[0] = -reach;
  x[1] = reach, y[1] = -reach;
  x[2] = reach, y[2] = reach;
  x[3] = -reach, y[3] = reach;
}

void PowerCell::cut_by_wall(real offset_x, real offset_y, real nx, real ny) noexcept {
  // Water side: (p - offset) . n >= 0  <=>  p . (-n) <= -(offset . n).
  clip(-nx, -ny, -(offset_x * nx + offset_y * ny));
}

void PowerCell::clip(real ax, real ay, real b) noexcept {
  if (empty()) return;
  const auto &x = x_[current_], &y = y_[current_];
  auto &cx = x_[1 - current_], &cy = y_[1 - current_];
  int kept = 0;
  real farthest2 = 0;
  auto keep = [&](real px, real py) {
    if (kept == capacity) return;
    cx[kept] = px;
    cy[kept] = py;
    farthest2 = std::max(farthest2, px * px + py * py);
    ++kept;
  };
  for (int k = 0; k < count_; ++k) {
    const int l = k + 1 == count_ ? 0 : k + 1;
    const real sk = x[k] * ax + y[k] * ay - b, sl = x[l] * ax + y[l] * ay - b;
    if (sk <= 0) keep(x[k], y[k]);
    if ((sk < 0 && sl > 0) || (sk > 0 && sl < 0)) {
      const real t = sk / (sk - sl);
      keep(x[k] + t * (x[l] - x[k]), y[k] + t * (y[l] - y[k]));
    }
  }
  current_ = 1 - current_;
  count_ = kept;
  farthest2_ = farthest2;
}

real PowerCell::area() const noexcept {
  if (empty()) return 0;
  const auto &x = x_[current_], &y = y_[current_];
  real twice = 0;
  for (int k = 0; k < count_; ++k) {
    const int l = k + 1 == count_ ? 0 : k + 1;
    twice += x[k] * y[l] - x[l] * y[k];
  }
  return 0.5 * std::abs(twice);
}

}  // namespace sphswe::geometry

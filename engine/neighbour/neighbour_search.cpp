#include "sphswe/neighbour/neighbour_search.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sphswe {

NeighbourSearch::NeighbourSearch(int dimension, SortPolicy policy) : dimension_(dimension), policy_(policy) {
  if (dimension != 1 && dimension != 2) throw std::logic_error("neighbour search: dimension must be 1 or 2");
  if (!(policy.skin_fraction >= 0 && policy.skin_fraction < 0.9))
    throw std::logic_error("neighbour search: skin fraction must be in [0, 0.9)");
  if (policy.every_steps < 1) throw std::logic_error("neighbour search: every_steps must be >= 1");
}

bool NeighbourSearch::update(ParticleStore& store, FieldId x, FieldId y, FieldId h, real lookahead, real h_wanted) {
  const std::size_t n = store.size();
  const real* px = store.data(x);
  const real* py = dimension_ == 2 ? store.data(y) : nullptr;
  const real* ph = store.data(h);
  const real h_cap = policy_.h_cap;

  struct Extremes {
    real displacement2 = 0, h_max = 0;
  };
  const bool same_particles = n == size_at_sort_ && store.order_generation() == generation_at_sort_ &&
                              store.marked_count() == 0;
  const Extremes e = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 4096), Extremes{},
      [&](const tbb::blocked_range<std::size_t>& r, Extremes acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          acc.h_max = std::max(acc.h_max, std::min(ph[i], h_cap));
          if (same_particles) {
            const real dx = px[i] - x_at_sort_[i];
            const real dy = py ? py[i] - y_at_sort_[i] : 0;
            acc.displacement2 = std::max(acc.displacement2, dx * dx + dy * dy);
          }
        }
        return acc;
      },
      [](Extremes a, const Extremes& b) {
        a.displacement2 = std::max(a.displacement2, b.displacement2);
        a.h_max = std::max(a.h_max, b.h_max);
        return a;
      });
  max_displacement_ = std::sqrt(e.displacement2);
  ++updates_since_sort_;
  const real h_max = std::max(e.h_max, std::min(h_wanted, h_cap));

  const real cell = grid_.cell_size();
  const bool skin_broken = 2 * h_max + 2 * (max_displacement_ + lookahead) > cell;
  // Cells far larger than needed waste pair checks: re-size when h has shrunk a lot.
  const bool cells_too_coarse = 2 * h_max < 0.5 * cell * (1 - policy_.skin_fraction);
  const bool sorted = resort_requested_ || !same_particles || skin_broken || cells_too_coarse ||
                      updates_since_sort_ >= policy_.every_steps;
  if (sorted) resort(store, x, y, h, h_max);
  h_limit_ = std::min(policy_.h_cap, grid_.cell_size() / 2 - max_displacement_ - lookahead);
  return sorted;
}

void NeighbourSearch::resort(ParticleStore& store, FieldId x, FieldId y, FieldId h, real h_search_max) {
  const bool empty = store.size() == store.marked_count();
  if (!empty && (!(h_search_max > 0) || !std::isfinite(h_search_max)))
    throw std::runtime_error("neighbour search: smoothing lengths must be positive and finite");
  const real cell_size = empty ? 1 : 2 * h_search_max * (1 + policy_.h_growth) / (1 - policy_.skin_fraction);
  grid_.bin(dimension_, store.data(x), dimension_ == 2 ? store.data(y) : nullptr, store.size(), cell_size,
            store.removal_marks());
  store.apply_permutation(grid_.permutation());

  const std::size_t n = store.size();
  if (x_at_sort_.size() < n) x_at_sort_.reset(store.capacity());  // reused between sorts
  std::copy_n(store.data(x), n, x_at_sort_.data());
  if (dimension_ == 2) {
    if (y_at_sort_.size() < n) y_at_sort_.reset(store.capacity());
    std::copy_n(store.data(y), n, y_at_sort_.data());
  }
  size_at_sort_ = n;
  generation_at_sort_ = store.order_generation();
  updates_since_sort_ = 0;
  max_displacement_ = 0;
  resort_requested_ = false;
  ++sorts_;
}

}  // namespace sphswe

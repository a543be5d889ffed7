#pragma once
// Keeps a CellGrid valid for a particle store as particles move, re-sorting rarely.
//
// Sort policy (README, "Architecture"): the grid is built with
//   cell_size = 2 h_grid (1 + h_growth) / (1 - skin_fraction),  h_grid = min(max_i h_i, h_cap),
// so a skin of skin_fraction * cell_size is left for motion and h may grow by h_growth.
// Between sorts the cells and the particle order stay as they were; every candidate pair is
// still found as long as
//   2 max_i min(h_i, h_cap) + 2 (max_i |r_i - r_i(at sort)| + lookahead) <= cell_size.
// update() re-bins (Morton sort + permutation of every field) when that fails, every
// `every_steps` calls, when particles were added or marked for removal, or when the store
// was reordered by someone else. The search radius of particle i is 2 min(h_i, h_cap): the
// cap keeps one very shallow particle (whose h grows as d -> 0) from coarsening the grid.
#include <cstdint>

#include "sphswe/core/particle_store.hpp"
#include "sphswe/neighbour/cell_grid.hpp"

namespace sphswe {

struct SortPolicy {
  std::int64_t every_steps = 100;  ///< re-sort at least this often (calls to update)
  real skin_fraction = 0.2;        ///< part of the cell size kept for motion between sorts
  real h_cap = 1e300;              ///< largest smoothing length the grid is sized for (m)
  real h_growth = 0.1;             ///< cells allow h to grow by this fraction between sorts
};

class NeighbourSearch {
 public:
  NeighbourSearch(int dimension, SortPolicy policy);

  /// Makes grid() valid for the store's current state; returns true if it re-sorted (then
  /// the store's order changed and marked particles are gone). `y` is ignored in 1D.
  /// `lookahead` is how far particles may still move before the next update (max |u| dt
  /// of the coming step), so the grid stays valid through it.
  /// `h_wanted` is the largest smoothing length the model would like (before clamping to
  /// h_limit()); the grid is sized for at least that, so clamping never feeds on itself.
  bool update(ParticleStore& store, FieldId x, FieldId y, FieldId h, real lookahead = 0, real h_wanted = 0);
  /// Largest smoothing length the grid can serve until the next update (m): a model clamps
  /// its h to min(h_cap, h_limit()) so no neighbour can be missed.
  real h_limit() const noexcept { return h_limit_; }
  /// The next update() re-sorts whatever the displacement.
  void request_resort() noexcept { resort_requested_ = true; }

  const CellGrid& grid() const noexcept { return grid_; }
  int dimension() const noexcept { return dimension_; }
  const SortPolicy& policy() const noexcept { return policy_; }
  std::int64_t sort_count() const noexcept { return sorts_; }
  /// Largest displacement since the last sort, as of the last update().
  real max_displacement() const noexcept { return max_displacement_; }

 private:
  void resort(ParticleStore& store, FieldId x, FieldId y, FieldId h, real h_search_max);

  int dimension_;
  SortPolicy policy_;
  CellGrid grid_;
  AlignedBuffer<real> x_at_sort_, y_at_sort_;
  std::size_t size_at_sort_ = 0;
  std::uint64_t generation_at_sort_ = ~std::uint64_t{0};
  std::int64_t updates_since_sort_ = 0, sorts_ = 0;
  real max_displacement_ = 0;
  real h_limit_ = 0;
  bool resort_requested_ = true;
};

}  // namespace sphswe

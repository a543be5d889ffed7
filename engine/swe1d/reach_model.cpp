#include "sphswe/swe1d/reach_model.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "sphswe/core/error.hpp"
#include "sphswe/neighbour/traversal.hpp"
#include "sphswe/sph/lattice_renormalisation.hpp"
#include "sphswe/sph/wendland_kernel.hpp"

namespace sphswe::swe1d {
namespace {

using Kernel = WendlandC2<1>;

FieldRegistry make_registry() {
  FieldRegistry r;
  auto hot = [&](const char* name, const char* units, const char* what, real pad = 0, bool out = false) {
    return r.add({name, units, what, FieldAccess::hot, pad, out});
  };
  auto cold = [&](const char* name, const char* units, const char* what, real pad = 0, bool out = false) {
    return r.add({name, units, what, FieldAccess::cold, pad, out});
  };
  // Rewritten for every particle after each neighbour update's sort, before any read: not
  // permuted (FieldInfo::carried).
  auto scratch = [&](const char* name, const char* units, const char* what, real pad = 0) {
    return r.add({name, units, what, FieldAccess::cold, pad, false, false});
  };
  // Order matters only for readability; FieldIds are looked up by name below.
  hot("sg", "m", "global chainage (reach offset + s), the neighbour-search coordinate", 1e30);
  hot("h", "m", "smoothing length", 1, true);
  hot("m", "m^3", "water volume carried by the particle (constant)", 0, true);
  hot("u", "m/s", "velocity along the reach", 0, true);
  hot("A", "m^2", "wetted cross-section area", 1, true);
  hot("level", "m", "water-surface level d + zb", 0, true);
  hot("c", "m/s", "celerity sqrt(g A / B)");
  hot("phi", "1", "compression switch: weight of the conservative pressure form");
  hot("P", "m^4/s^2", "g I1(d): hydrostatic thrust over water density");
  hot("inv_l", "1", "inverse gradient renormalisation sum, kernel h_i", 1);
  hot("inv_lbar", "1", "inverse gradient renormalisation sum, kernel (h_i + h_j)/2", 1);
  hot("div", "1/s", "velocity divergence du/ds (renormalised)");
  hot("grad_level", "1", "water-surface slope d(level)/ds (renormalised)");
  hot("one_sided", "1", "how one-sided the neighbourhood is: 0 inside the water, 1 at an edge");
  hot("shore", "1", "1 at an edge held by a rising bed (a shore), 0 inside or at an open front");
  hot("zb", "m", "bed elevation", 0, true);
  hot("B", "m", "top width", 1, true);
  cold("s", "m", "chainage along the reach", 0, true);
  cold("x", "m", "centreline x at the particle's chainage", 0, true);
  cold("y", "m", "centreline y at the particle's chainage", 0, true);
  cold("d", "m", "depth above the bed", 0, true);
  cold("Q", "m^3/s", "discharge A u", 0, true);
  cold("reach", "1", "index of the reach (order of [[reach]] in the case file)", 0, true);
  cold("role", "1", "0: water; 1: buffer particle beyond an open end (imposed state, not stored water)", 0, true);
  scratch("sg0", "m", "global chainage at the start of the step");
  scratch("u0", "m/s", "velocity at the start of the step");
  scratch("A0", "m^2", "area at the start of the step", 1);
  cold("dudt", "m/s^2", "velocity rate");
  cold("dAdt", "m^2/s", "area rate");
  cold("blend_k", "1", "cross-section station below the particle");
  cold("blend_t", "1", "weight of the next station");
  cold("radius", "m", "hydraulic radius A / P", 1);
  cold("manning", "s/m^(1/3)", "Manning n of the particle's reach");
  return r;
}

}  // namespace

ReachModel::ReachModel(std::vector<ReachSetup> reaches, Solver1DConfig config)
    : reaches_(std::move(reaches)), config_(config), store_("particles1d", [] {
        FieldRegistry r = make_registry();
        return r;
      }()),
      search_(1, config.sort), scratch_(std::make_unique<Scratch>()) {
  lattice_inv_lbar_ = 1 / lattice_lbar<1>(config_.h_factor);
  const FieldRegistry& reg = store_.registry();
  // Each id by its own name, so the order of the Fields members cannot go out of step.
  f_.sg = reg.require("sg");
  f_.h = reg.require("h");
  f_.m = reg.require("m");
  f_.u = reg.require("u");
  f_.A = reg.require("A");
  f_.level = reg.require("level");
  f_.c = reg.require("c");
  f_.phi = reg.require("phi");
  f_.P = reg.require("P");
  f_.inv_l = reg.require("inv_l");
  f_.inv_lbar = reg.require("inv_lbar");
  f_.div = reg.require("div");
  f_.grad_level = reg.require("grad_level");
  f_.one_sided = reg.require("one_sided");
  f_.shore = reg.require("shore");
  f_.zb = reg.require("zb");
  f_.B = reg.require("B");
  f_.s = reg.require("s");
  f_.x = reg.require("x");
  f_.y = reg.require("y");
  f_.d = reg.require("d");
  f_.Q = reg.require("Q");
  f_.reach = reg.require("reach");
  f_.role = reg.require("role");
  f_.sg0 = reg.require("sg0");
  f_.u0 = reg.require("u0");
  f_.A0 = reg.require("A0");
  f_.dudt = reg.require("dudt");
  f_.dAdt = reg.require("dAdt");
  f_.blend_k = reg.require("blend_k");
  f_.blend_t = reg.require("blend_t");
  f_.radius = reg.require("radius");
  f_.manning = reg.require("manning");

  if (reaches_.empty()) throw InputError("1D model: no reach");
  for (std::size_t r = 0; r < reaches_.size(); ++r) {
    for (std::size_t q = 0; q < r; ++q)
      if (reaches_[q].reach->name() == reaches_[r].reach->name())
        throw InputError("two reaches are named '" + reaches_[r].reach->name() + "'");
  }
  offset_.assign(reaches_.size(), 0);
  end_index_.assign(reaches_.size(), {-1, -1});
  end_bed_slope_.assign(reaches_.size(), {0, 0});
  for (std::size_t r = 0; r < reaches_.size(); ++r) {
    const Reach& reach = *reaches_[r].reach;
    // The bed beyond an end continues with the slope over the last spacing (buffer particles).
    const real ds = std::min(reaches_[r].spacing, 0.5 * reach.length());
    end_bed_slope_[r] = {reach.end_slope(true, ds), reach.end_slope(false, ds)};
    for (bool upstream : {true, false}) {
      const auto& condition = upstream ? reaches_[r].upstream_boundary : reaches_[r].downstream_boundary;
      if (!condition) continue;
      end_index_[r][upstream ? 0 : 1] = static_cast<int>(open_ends_.size());
      OpenEnd end;
      end.reach = r;
      end.upstream = upstream;
      end.condition = &*condition;
      end.port.spacing = reaches_[r].spacing;
      open_ends_.push_back(end);
    }
  }
  // A particle whose volume is a sliver (a segment cut by a shoreline) would get a tiny h and
  // see no neighbour: h never drops below half the reach's nominal smoothing length.
  for (const ReachSetup& setup : reaches_) h_floor_.push_back(0.5 * config_.h_factor * setup.spacing);
  min_split_volume_.assign(reaches_.size(), 0);
  for (std::size_t r = 0; r < reaches_.size(); ++r) place_particles(r);
  water_count_ = store_.size();  // all water: buffers are made by the first boundary update

  // Largest initial h sets the cap; reaches are then laid out along one global axis with
  // gaps wider than any cell, so the 1D grid never mixes reaches.
  real h_max = 0;
  for (std::size_t i = 0; i < store_.size(); ++i) h_max = std::max(h_max, store_.data(f_.h)[i]);
  if (!(h_max > 0)) throw InputError("1D model: the initial state has no water (no particles)");
  h_cap_ = config_.h_cap_factor * h_max;
  search_ = NeighbourSearch(1, SortPolicy{config_.sort.every_steps, config_.sort.skin_fraction, h_cap_,
                                          config_.sort.h_growth});
  const real gap = 8 * h_cap_ / (1 - config_.sort.skin_fraction) + 1;
  real next = 0;
  for (std::size_t r = 0; r < reaches_.size(); ++r) {
    offset_[r] = next;
    next += reaches_[r].reach->length() + gap;
  }
  for (std::size_t i = 0; i < store_.size(); ++i) {
    store_.data(f_.sg)[i] = offset_[reach_of(i)] + store_.data(f_.s)[i];
    // Splitting stops at a millionth of the largest initial volume of the reach.
    const std::size_t r = reach_of(i);
    min_split_volume_[r] = std::max(min_split_volume_[r], 1e-6 * store_.data(f_.m)[i]);
  }
}

std::size_t ReachModel::reach_index(const std::string& name) const {
  for (std::size_t r = 0; r < reaches_.size(); ++r)
    if (reaches_[r].reach->name() == name) return r;
  throw InputError("no reach named '" + name + "'");
}

void ReachModel::place_particles(std::size_t r) {
  const ReachSetup& setup = reaches_[r];
  const Reach& reach = *setup.reach;
  const StationSeries& sections = reach.sections();
  const real length = reach.length();
  // Initial area and velocity at s from the pieces (last piece covering s wins; none: dry).
  auto state_at = [&](real s, real& area, real& velocity) {
    area = 0;
    velocity = 0;
    for (const InitialPiece& p : setup.initial) {
      if (!(s >= p.from && s < p.to)) continue;
      const SectionBlend blend = sections.blend_at(s);
      const real zb = reach.bed(blend, s);
      const real d = p.depth ? *p.depth : std::max(real(0), *p.level + p.level_slope * (s - p.from) - zb);
      area = d > 0 ? sections.area(blend, d) : 0;
      velocity = p.velocity ? *p.velocity : (area > 0 && p.discharge ? *p.discharge / area : 0);
    }
  };
  // Cumulative volume M(s) = int A ds on a fine uniform grid (trapezoid rule, with the
  // sample points offset so a discontinuity between pieces is resolved to the grid step).
  const std::size_t samples = std::max<std::size_t>(20000, static_cast<std::size_t>(20 * length / setup.spacing));
  const real ds = length / static_cast<real>(samples);
  std::vector<real> cumulative(samples + 1, 0);
  real area_max = 0;
  for (std::size_t k = 0; k < samples; ++k) {
    real a, v;
    state_at((static_cast<real>(k) + 0.5) * ds, a, v);  // midpoint rule per sub-interval
    cumulative[k + 1] = cumulative[k] + a * ds;
    area_max = std::max(area_max, a);
  }
  const real total = cumulative.back();
  if (!(total > 0)) return;  // a dry reach
  // Equal mass: m = A_max * spacing, particles at the volume centroids of equal-volume
  // segments. Uniform: one particle per spacing, carrying the segment's volume.
  std::vector<std::pair<real, real>> placed;  // (s, volume)
  auto s_of_volume = [&](real target) {
    auto it = std::lower_bound(cumulative.begin(), cumulative.end(), target);
    const std::size_t k = std::clamp<std::size_t>(static_cast<std::size_t>(it - cumulative.begin()), 1, samples);
    const real m0 = cumulative[k - 1], m1 = cumulative[k];
    const real t = m1 > m0 ? (target - m0) / (m1 - m0) : 0.5;
    return (static_cast<real>(k - 1) + t) * ds;
  };
  if (setup.equal_mass) {
    const real m_target = area_max * setup.spacing;
    const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(total / m_target)));
    const real m = total / static_cast<real>(n);
    for (std::size_t k = 0; k < n; ++k) placed.emplace_back(s_of_volume((static_cast<real>(k) + 0.5) * m), m);
  } else {
    // Uniform: each wet stretch (between walls and shorelines) is tiled with whole segments of
    // about the spacing, so a shoreline never cuts a segment into a sliver of tiny volume; one
    // particle per segment at its volume centroid, carrying the segment's volume.
    const auto at = [&](real s) {
      const real pos = std::clamp(s / ds, real(0), static_cast<real>(samples));
      const std::size_t q = std::min<std::size_t>(static_cast<std::size_t>(pos), samples - 1);
      return cumulative[q] + (pos - static_cast<real>(q)) * (cumulative[q + 1] - cumulative[q]);
    };
    std::size_t k = 0;
    while (k < samples) {
      if (!(cumulative[k + 1] > cumulative[k])) {
        ++k;
        continue;
      }
      std::size_t end = k;
      while (end < samples && cumulative[end + 1] > cumulative[end]) ++end;
      const real from = static_cast<real>(k) * ds, to = static_cast<real>(end) * ds;
      const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround((to - from) / setup.spacing)));
      const real dx = (to - from) / static_cast<real>(n);
      for (std::size_t q = 0; q < n; ++q) {
        const real lo = from + static_cast<real>(q) * dx;
        const real volume = at(lo + dx) - at(lo);
        if (volume > 1e-12 * total) placed.emplace_back(s_of_volume(at(lo) + 0.5 * volume), volume);
      }
      k = end;
    }
  }
  const std::size_t first = store_.append(placed.size());
  for (std::size_t k = 0; k < placed.size(); ++k) {
    const std::size_t i = first + k;
    const real s = placed[k].first;
    real a, v;
    state_at(s, a, v);
    if (!(a > 0)) {  // the centroid fell on a dry spot inside the segment: take the segment mean
      a = placed[k].second / setup.spacing;
    }
    store_.data(f_.s)[i] = s;
    store_.data(f_.m)[i] = placed[k].second;
    store_.data(f_.A)[i] = a;
    store_.data(f_.u)[i] = v;
    store_.data(f_.reach)[i] = static_cast<real>(r);
    store_.data(f_.manning)[i] = setup.manning;
    store_.data(f_.h)[i] = std::max(config_.h_factor * placed[k].second / a, h_floor_[r]);
    store_.data(f_.inv_l)[i] = 1;
    store_.data(f_.inv_lbar)[i] = 1;
  }
}

real ReachModel::wall_position(std::size_t r, bool upstream) const noexcept {
  return offset_[r] + (upstream ? 0 : reaches_[r].reach->length());
}

IndexRange ReachModel::wall_zone(std::size_t r, bool upstream) const noexcept {
  const CellGrid& grid = search_.grid();
  const real wall = wall_position(r, upstream);
  const real reach_width = 2 * grid.cell_size();
  const real lo = upstream ? wall : wall - reach_width;
  const real hi = upstream ? wall + reach_width : wall;
  std::int64_t c_lo, c_hi, unused;
  grid.cell_coordinates(lo, 0, c_lo, unused);
  grid.cell_coordinates(hi, 0, c_hi, unused);
  c_lo = std::max<std::int64_t>(c_lo, 0);
  if (c_hi < c_lo) return {0, 0};
  return grid.particles_in_key_range(static_cast<std::uint64_t>(c_lo), static_cast<std::uint64_t>(c_hi));
}

template <class PairBody>
void ReachModel::for_each_wall_pair(PairBody&& body) const {
  // Every particle near a wall with the mirror image of every particle near that wall whose
  // image lies within the larger of the two supports: every pair body is a kernel of h_i, h_j
  // or their mean, zero beyond that, so the skipped pairs would add exact zeros. (The zone is
  // two cells wide, and cells are sized by the largest h anywhere: after a rarefaction has
  // stretched some particles it held tens of particles, and its all-pairs loop was a third of
  // a closed reach's step.)
  const real* sg = store_.data(f_.sg);
  const real* h = store_.data(f_.h);
  const real reach_factor = Kernel::support * (1 + 1e-12);  // a hair wide: the body's r rounds otherwise
  for (std::size_t r = 0; r < reaches_.size(); ++r)
    for (bool upstream : {true, false}) {
      if (!is_wall(r, upstream)) continue;
      const IndexRange zone = wall_zone(r, upstream);
      const real wall = wall_position(r, upstream);
      for (ParticleIndex i = zone.begin; i < zone.end; ++i)
        for (ParticleIndex j = zone.begin; j < zone.end; ++j)
          if (std::abs(sg[i] + sg[j] - 2 * wall) < reach_factor * std::max(h[i], h[j])) body(i, j, wall);
    }
}

void ReachModel::split_thin_particles() {
  // A particle stretched so thin that its h would pass the cap (a front running onto a dry
  // bed, a shoreline) splits in two: half the volume each, at the centroids of the two halves
  // of its length m/A, same velocity and area (volume, momentum and centroid are kept; after
  // Vacondio, Rogers & Stansby 2012, reduced to 1D). The cap then never binds, and the thin
  // edge of the water keeps its resolution instead of coasting on isolated particles.
  const std::size_t n = store_.size();
  real *m = store_.data(f_.m), *A = store_.data(f_.A), *sg = store_.data(f_.sg);
  std::vector<ParticleIndex> thin;
  for (std::size_t i = 0; i < n; ++i)
    // Not at a shore: a receding shoreline's last particle would spread its daughters up the
    // dry slope. There the cap holds instead.
    if (config_.h_factor * m[i] / A[i] > h_cap_ && m[i] > min_split_volume_[reach_of(i)] &&
        store_.data(f_.shore)[i] < 0.5 && store_.data(f_.role)[i] == 0)
      thin.push_back(static_cast<ParticleIndex>(i));
  if (thin.empty()) return;
  const std::size_t first = store_.append_copies(thin);
  m = store_.data(f_.m);
  A = store_.data(f_.A);
  sg = store_.data(f_.sg);
  real* h = store_.data(f_.h);
  for (std::size_t k = 0; k < thin.size(); ++k) {
    const std::size_t parent = thin[k], child = first + k;
    const std::size_t r = reach_of(parent);
    // Daughters at the centroids of the two halves, but never more than a quarter of the
    // capped kernel length away: a particle whose area collapsed between two checks would
    // otherwise throw a daughter far up a dry slope.
    const real quarter = std::min(0.25 * m[parent] / A[parent], 0.25 * h_cap_ / config_.h_factor);
    const real lo = wall_position(r, true), hi = wall_position(r, false);
    const real centre = sg[parent];
    sg[parent] = std::clamp(centre - quarter, lo + 1e-9 * (hi - lo), hi);
    sg[child] = std::clamp(centre + quarter, lo, hi - 1e-9 * (hi - lo));
    m[parent] *= 0.5;
    m[child] = m[parent];
    h[parent] = h[child] = std::min(std::max(config_.h_factor * m[parent] / A[parent], h_floor_[r]), h_cap_);
  }
  split_count_ += thin.size();
  water_count_ += thin.size();
}

namespace {

/// max and min as std::max(a, b) and std::min(a, b) give them, for a scalar or lane by lane
/// (NaN where they give NaN; the SIMD instructions treat NaN otherwise).
template <class T>
T std_max(const T& a, const T& b) noexcept {
  return select(a < b, b, a);
}
template <class T>
T std_min(const T& a, const T& b) noexcept {
  return select(b < a, b, a);
}

/// A particle's state from its area, mass, bed and the section's geometry at its depth d
/// (top width, area, wetted perimeter and thrust there): one particle or a batch of them.
template <class T>
struct SectionDerived {
  T B, level, c, radius, P, h;
};
template <class T>
SectionDerived<T> section_derived(const T& A, const T& m, const T& zb, const T& d, const T& top_width, const T& area,
                                  const T& perimeter, const T& thrust, real g, real h_factor, real h_floor,
                                  real h_limit) noexcept {
  SectionDerived<T> s;
  s.B = std_max(top_width, T(1e-12));
  s.level = zb + d;
  if constexpr (std::is_same_v<T, real>) s.c = std::sqrt(T(g) * A / s.B);
  else s.c = xsimd::sqrt(T(g) * A / s.B);
  s.radius = select(perimeter > T(0), area / perimeter, T(0));
  s.P = T(g) * thrust;  // the pressure force over the section
  s.h = std_min(std_max(T(h_factor) * m / A, T(h_floor)), T(h_limit));
  return s;
}

}  // namespace

void ReachModel::derive_particle_state(std::span<const std::size_t> only) {
  // Per particle: section blend, bed, depth from area, width, level, celerity, h, thrust.
  const real g = config_.gravity;
  const real h_limit = std::min(h_cap_, search_.h_limit());
  const std::size_t n = store_.size();
  // The field pointers are taken once: the section queries are calls the compiler cannot see
  // through, so in the loop it re-derived every pointer after each of them.
  const real *sg = store_.data(f_.sg), *A = store_.data(f_.A), *m = store_.data(f_.m), *reach = store_.data(f_.reach);
  real *s_out = store_.data(f_.s), *blend_k = store_.data(f_.blend_k), *blend_t = store_.data(f_.blend_t);
  real *d_out = store_.data(f_.d), *B_out = store_.data(f_.B), *zb_out = store_.data(f_.zb);
  real *level = store_.data(f_.level), *c = store_.data(f_.c), *radius = store_.data(f_.radius), *h = store_.data(f_.h);
  real* P = store_.data(f_.P);
  const bool by_summation = config_.depth_by_summation;
  const auto put = [&](auto i, const auto& d, const auto& zb, const auto& s) {
    using T = std::decay_t<decltype(d)>;
    const auto store = [&](real* p, const T& v) {
      if constexpr (std::is_same_v<T, real>) p[i] = v;
      else v.store_unaligned(p + i);
    };
    store(d_out, d);
    store(B_out, s.B);
    store(zb_out, zb);
    store(level, s.level);
    store(c, s.c);
    store(radius, s.radius);
    store(P, s.P);
    if (!by_summation) store(h, s.h);
  };
  const auto lane_blend = [&](std::size_t i, std::size_t r) {
    const StationSeries& sections = reaches_[r].reach->sections();
    const real s = sg[i] - offset_[r];
    const SectionBlend blend = sections.blend_at(s);
    s_out[i] = s;
    blend_k[i] = static_cast<real>(blend.k);
    blend_t[i] = blend.t;
    return blend;
  };
  const auto one = [&](std::size_t i) {
    const auto r = static_cast<std::size_t>(reach[i]);
    const StationSeries& sections = reaches_[r].reach->sections();
    const SectionBlend blend = lane_blend(i, r);
    const real d = sections.depth_of_area(blend, A[i]);
    const real zb = bed_at(r, blend, s_out[i]);
    put(i, d, zb,
        section_derived(A[i], m[i], zb, d, sections.top_width(blend, d), sections.area(blend, d),
                        sections.wetted_perimeter(blend, d), sections.thrust(blend, d), g, config_.h_factor,
                        h_floor_[r], h_limit));
  };
  if (!only.empty()) {
    for (std::size_t i : only) one(i);
    return;
  }
  // A block of particles of one reach whose geometry is one table's (a prismatic stretch, the
  // common case) takes its depth and section geometry a batch at a time: the square roots and
  // divisions were most of this pass. Lane for lane the same operations as `one` (round-off).
  const std::size_t blocks = n / simd_width;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks + 1, 128), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t b = range.begin(); b != range.end(); ++b) {
      const std::size_t i0 = b * simd_width;
      if (b == blocks) {  // the tail
        for (std::size_t i = i0; i < n; ++i) one(i);
        continue;
      }
      const auto r = static_cast<std::size_t>(reach[i0]);
      const StationSeries& sections = reaches_[r].reach->sections();
      alignas(64) real zb_lanes[simd_width];
      bool batch = true;
      std::uint32_t k = 0;
      for (std::size_t l = 0; l < simd_width && batch; ++l) {
        const std::size_t i = i0 + l;
        batch = static_cast<std::size_t>(reach[i]) == r;
        if (!batch) break;
        const SectionBlend blend = lane_blend(i, r);
        if (l == 0) k = blend.k;
        batch = sections.one_table(blend) && blend.k == k;
        zb_lanes[l] = bed_at(r, blend, s_out[i]);
      }
      if (!batch) {
        for (std::size_t i = i0; i < i0 + simd_width; ++i) one(i);
        continue;
      }
      using T = real_batch;
      const SectionTable& table = sections.table(k);
      const T area = T::load_unaligned(A + i0), zb = T::load_aligned(zb_lanes);
      const T d = table.depth_of_area(area);
      const SectionTable::Geometry geometry = table.geometry(d);
      put(i0, d, zb,
          section_derived(area, T::load_unaligned(m + i0), zb, d, geometry.B, geometry.A, geometry.P, geometry.I1, g,
                          config_.h_factor, h_floor_[r], h_limit));
    }
  });
}

namespace {

/// Broadcast state of particle i for the pair loops.
template <class T>
struct ParticleI {
  T s, u, A, h, inv_h, c, level, zb, P, phi, B, inv_l, inv_lbar, grad_level, one_sided, shore;
};

template <class T>
struct MomentSums {
  T l = T(0), lbar = T(0), div = T(0), grad_level = T(0), edge = T(0), shepard = T(0);
};

/// Pass 1 pair body: gradient renormalisation sums (own h and pair-mean h), the velocity
/// divergence and the level gradient (difference forms).
template <class T, class Mask>
inline void moment_pair(MomentSums<T>& acc, const ParticleI<T>& i, const T& sj, const T& uj, const T& mj,
                        const T& Aj, const T& hj, const T& levelj, const Mask& lanes) {
  const T r = i.s - sj;
  const T ar = xsimd::abs(r);
  const T F = Kernel::gradient_factor(ar, i.inv_h);
  const T Fbar = Kernel::gradient_factor(ar, T(2) / (i.h + hj));
  const T Vj = mj / Aj;
  acc.l -= select(lanes, Vj * r * r * F, T(0));
  acc.lbar -= select(lanes, Vj * r * r * Fbar, T(0));
  acc.div += select(lanes, Vj * (uj - i.u) * r * F, T(0));
  acc.grad_level += select(lanes, Vj * (levelj - i.level) * r * F, T(0));
  acc.edge += select(lanes, Vj * r * Fbar, T(0));  // sum V_j W'_ij: zero inside, one-sided at an edge
  acc.shepard += select(lanes, Vj * Kernel::value(ar, T(2) / (i.h + hj)), T(0));  // ~1 inside, ~1/2 at an edge
}

template <class T>
struct RateSums {
  T diffusion = T(0), du = T(0);
  T diffusion_linear = T(0);  ///< the part of the diffusion a linear surface explains, not yet taken out
  T shore_zone = T(0);        ///< largest shore weight among the neighbours
};

/// Pass 2 pair body: level diffusion, hybrid pressure, bed, viscosity.
template <class T, class Mask>
inline void rate_pair(RateSums<T>& acc, const ParticleI<T>& i, const T& sj, const T& uj, const T& mj, const T& Aj,
                      const T& hj, const T& cj, const T& levelj, const T& zbj, const T& Pj,
                      const T& Bj, const T& inv_lbarj, const T& grad_levelj, const T& one_sidedj,
                      const T& shorej, real g, real alpha, real beta, const Mask& lanes) {
  const T r = i.s - sj;
  const T ar = xsimd::abs(r);
  const T h_ij = T(0.5) * (i.h + hj);
  const T c_ij = T(0.5) * (i.c + cj);
  const T A_ij = T(0.5) * (i.A + Aj);
  const T Fij = Kernel::gradient_factor(ar, T(1) / h_ij);
  const T Vj = mj / Aj;
  const T uij = i.u - uj;

  // Level diffusion, Laplacian in Brookshaw's form 2 sum V_j (psi_i - psi_j) F_ij. At an edge
  // of the water the one-sided Laplacian of a sloping surface is not zero and would drain
  // the edge: there Antuono et al.'s (2010, delta-SPH) gradient correction takes out the part
  // of the difference a linear surface explains. Inside it stays off, where it would also
  // take the smoothing out of shocks. Within a kernel support of a shore it is taken out in
  // full (pass_rates, with the not-yet-corrected part summed here): there every neighbourhood
  // is cut by the shoreline, and a sloping surface must not drain or fill the edge.
  const T edge_weight = xsimd::max(i.one_sided, one_sidedj);
  const T linear = T(0.5) * (i.grad_level + grad_levelj) * r;
  const T diffusion_factor = T(2 * beta) * h_ij * c_ij * Vj * T(0.5) * (i.B + Bj) * Fij;
  const T diffusion = diffusion_factor * ((i.level - levelj) - edge_weight * linear);
  const T diffusion_linear = diffusion_factor * (T(1) - edge_weight) * linear;

  // Pressure, one formula for both forms (see the header):
  //   -(V_j / A_i) [2 psi_ij P_i + g A_ij (level_j - level_i)] W'_ij(h_ij) / Lbar_ij.
  // With psi = 1 it is the conservative P_i + P_j form on a flat prismatic bed (there
  // P_j - P_i = g A_ij (d_j - d_i) exactly for a rectangle); with psi = 0 it is the level-
  // difference form, exactly zero for a flat water surface over any bed and section.
  const T inv_lbar_ij = T(2) / (T(1) / i.inv_lbar + T(1) / inv_lbarj);
  // psi is particle i's own switch for the whole sum: the regulariser 2 P_i sum_j V_j W'_ij
  // cancels only over a full neighbourhood, so it must not be weighted pair by pair.
  // The level term is weighted by the mean area for approaching pairs (compression, where
  // shocks form: pair-antisymmetric, so momentum is conserved) and by A_i for receding pairs
  // (expansion: the velocity form, which does not over-drive a thin front from a deep
  // neighbour by A_j / A_i).
  const T approach = uij * r;
  const auto approaching = approach < T(0);
  const T level_weight = select(approaching, A_ij, i.A);
  // At a shore (weight shore_i) the regulariser is off (the bed holds the water), and the
  // level term is replaced by -g (d level/ds)_i, added in pass_rates (see there).
  // Hydrostatic reconstruction of the level difference (Audusse et al. 2004): levels below the
  // higher of the two beds count as that bed, so water lying below a neighbour's bed (a
  // shore, a film stranded up a slope) neither pulls nor is pulled by more than its depth.
  const T bed_top = xsimd::max(i.zb, zbj);
  const T level_difference = xsimd::max(levelj, bed_top) - xsimd::max(i.level, bed_top);
  T du = -(Vj / i.A) * (T(2) * i.phi * i.P + (T(1) - i.shore) * T(g) * level_weight * level_difference) * r * Fij *
         inv_lbar_ij;

  // Monaghan viscosity for approaching pairs, conservative with m_j and the mean area.
  const T mu = h_ij * approach / (r * r + T(0.01) * h_ij * h_ij);
  du += select(approach < T(0), T(alpha) * c_ij * mu / A_ij * mj * r * Fij, T(0));

  acc.diffusion += select(lanes, diffusion, T(0));
  acc.diffusion_linear += select(lanes, diffusion_linear, T(0));
  acc.du += select(lanes, du, T(0));
  acc.shore_zone = xsimd::max(acc.shore_zone, select(lanes, select(ar < T(2) * h_ij, shorej, T(0)), T(0)));
}

/// Wall-ghost sums per particle, reused from pass to pass. Only particles near a wall get any:
/// a pass zeroes the entries the previous one wrote rather than the whole store's (that memset,
/// twice a rates evaluation, was 5 % of a long reach's step).
template <class Sums>
struct GhostSums {
  std::vector<Sums> sums;
  std::vector<ParticleIndex> written;
  std::size_t lo = 0, hi = 0;  ///< the written indices lie in [lo, hi)
  void start(std::size_t particles) {
    for (ParticleIndex i : written) sums[i] = Sums{};
    written.clear();
    lo = hi = 0;
    if (sums.size() < particles) sums.resize(particles);
  }
  Sums& write(ParticleIndex i) {
    lo = written.empty() ? i : std::min<std::size_t>(lo, i);
    hi = written.empty() ? i + 1 : std::max<std::size_t>(hi, i + 1);
    written.push_back(i);
    return sums[i];
  }
  /// Whether any of particles i0 ... i0 + count - 1 has ghost sums.
  bool touches(std::size_t i0, std::size_t count) const noexcept { return lo < i0 + count && i0 < hi; }
  const Sums& operator[](std::size_t i) const noexcept { return sums[i]; }
};

/// The ghost sums of a block of particles as lanes (zero where there are none).
MomentSums<real_batch> ghost_lanes(const GhostSums<MomentSums<real>>& ghost, std::size_t i0, std::size_t count) {
  MomentSums<real_batch> out;
  if (!ghost.touches(i0, count)) return out;
  alignas(64) real l[simd_width] = {}, lbar[simd_width] = {}, div[simd_width] = {}, grad_level[simd_width] = {},
                   edge[simd_width] = {}, shepard[simd_width] = {};
  for (std::size_t k = 0; k < count; ++k) {
    const MomentSums<real>& s = ghost[i0 + k];
    l[k] = s.l, lbar[k] = s.lbar, div[k] = s.div, grad_level[k] = s.grad_level, edge[k] = s.edge, shepard[k] = s.shepard;
  }
  using T = real_batch;
  out.l = T::load_aligned(l), out.lbar = T::load_aligned(lbar), out.div = T::load_aligned(div);
  out.grad_level = T::load_aligned(grad_level), out.edge = T::load_aligned(edge), out.shepard = T::load_aligned(shepard);
  return out;
}

RateSums<real_batch> ghost_lanes(const GhostSums<RateSums<real>>& ghost, std::size_t i0, std::size_t count) {
  RateSums<real_batch> out;
  if (!ghost.touches(i0, count)) return out;
  alignas(64) real diffusion[simd_width] = {}, du[simd_width] = {}, linear[simd_width] = {}, zone[simd_width] = {};
  for (std::size_t k = 0; k < count; ++k) {
    const RateSums<real>& s = ghost[i0 + k];
    diffusion[k] = s.diffusion, du[k] = s.du, linear[k] = s.diffusion_linear, zone[k] = s.shore_zone;
  }
  using T = real_batch;
  out.diffusion = T::load_aligned(diffusion), out.du = T::load_aligned(du);
  out.diffusion_linear = T::load_aligned(linear), out.shore_zone = T::load_aligned(zone);
  return out;
}

/// Stores the first `count` lanes of v at p + i0 (a whole batch where the block is full).
inline void store_lanes(real* p, std::size_t i0, std::size_t count, const real_batch& v) noexcept {
  if (count == simd_width) {
    v.store_unaligned(p + i0);
    return;
  }
  alignas(64) real lanes[simd_width];
  v.store_aligned(lanes);
  for (std::size_t k = 0; k < count; ++k) p[i0 + k] = lanes[k];
}

}  // namespace

struct ReachModel::Scratch {
  GhostSums<MomentSums<real>> ghost_moments;
  GhostSums<RateSums<real>> ghost_rates;
  std::vector<std::uint32_t> candidates_begin, candidates_end;  ///< per binned particle (candidate_bounds_1d)
  std::size_t binned = 0;
};

ReachModel::~ReachModel() = default;
ReachModel::ReachModel(ReachModel&&) noexcept = default;

void ReachModel::update_neighbours(real lookahead) {
  if (config_.split_thin && !config_.depth_by_summation) split_thin_particles();
  // The smoothing lengths the particles want (before the grid's clamp) size the grid, with
  // either area method: with summation, cells sized from the current (clamped) h let the
  // clamp and the cells shrink each other step by step until no particle had a neighbour.
  const std::size_t n = store_.size();
  const real *m = store_.data(f_.m), *A = store_.data(f_.A);
  real wanted = 0;
  for (std::size_t i = 0; i < n; ++i)
    wanted = std::max(wanted, std::max(config_.h_factor * m[i] / A[i], h_floor_[reach_of(i)]));
  // The candidate bounds follow the grid, which changes only when the search re-sorts.
  if (search_.update(store_, f_.sg, f_.sg, f_.h, lookahead, wanted))
    scratch_->binned = candidate_bounds_1d(search_.grid(), scratch_->candidates_begin, scratch_->candidates_end);
}

void ReachModel::pass_kernel_moments() {
  const real* sg = store_.data(f_.sg);
  const real* u = store_.data(f_.u);
  const real* m = store_.data(f_.m);
  const real* A = store_.data(f_.A);
  const real* h = store_.data(f_.h);
  const real* c = store_.data(f_.c);
  const real* level = store_.data(f_.level);
  const real *d = store_.data(f_.d), *role = store_.data(f_.role), *reach = store_.data(f_.reach);
  real *one_sided_out = store_.data(f_.one_sided), *shore_out = store_.data(f_.shore);
  real *inv_l_out = store_.data(f_.inv_l), *inv_lbar_out = store_.data(f_.inv_lbar), *div_out = store_.data(f_.div);
  real *grad_level_out = store_.data(f_.grad_level), *phi_out = store_.data(f_.phi);
  GhostSums<MomentSums<real>>& ghost = scratch_->ghost_moments;
  ghost.start(store_.size());
  // Mirror ghosts at walls (scalar: only a few particles).
  for_each_wall_pair([&](ParticleIndex i, ParticleIndex j, real wall) {
    const ParticleI<real> pi{sg[i], u[i], A[i], h[i], 1 / h[i], 0, level[i], 0, 0, 0, 0, 1, 1, 0, 0, 0};
    moment_pair(ghost.write(i), pi, 2 * wall - sg[j], -u[j], m[j], A[j], h[j], level[j], true);
  });
  const std::size_t binned = scratch_->binned, padded = store_.padded_size();
  const bool hybrid = config_.hybrid_pressure;
  const real rest_threshold = config_.rest_threshold;
  parallel_for_blocks_1d(binned, scratch_->candidates_begin.data(), scratch_->candidates_end.data(),
                         [&](std::size_t i0, std::size_t count, std::ptrdiff_t k_lo, std::ptrdiff_t k_hi) {
    using T = real_batch;
    const auto own = lanes_in(0, 0, static_cast<std::ptrdiff_t>(count));
    const T h_i = T::load_unaligned(h + i0);
    const ParticleI<T> pi{T::load_unaligned(sg + i0), T::load_unaligned(u + i0), T::load_unaligned(A + i0), h_i,
                          T(1) / h_i, T(0), T::load_unaligned(level + i0), T(0), T(0), T(0), T(0), T(1), T(1), T(0),
                          T(0), T(0)};
    MomentSums<T> acc;
    for_each_offset_within_1d(i0, count, k_lo, k_hi, binned, padded, sg, h, Kernel::support,
                              [&](std::ptrdiff_t j0, const auto& lanes) {
      const auto at = [&](const real* p) { return load_shifted(p, j0, binned, padded); };
      moment_pair(acc, pi, at(sg), at(u), at(m), at(A), at(h), at(level), lanes);
    });
    const MomentSums<T> wall = ghost_lanes(ghost, i0, count);
    const T l = acc.l + wall.l;
    const T lbar = acc.lbar + wall.lbar;
    const T div = acc.div + wall.div;
    const T grad_level = (acc.grad_level + wall.grad_level) / xsimd::max(l, T(0.25));
    // At a shoreline the neighbourhood is one-sided and L falls: bound the correction.
    const T inv_l = T(1) / xsimd::max(l, T(0.25));
    // The pressure renormalisation is bounded tighter: at an edge a large pair factor would
    // over-weight the few neighbours present and turn the outward push around.
    T inv_lbar = T(1) / xsimd::min(xsimd::max(lbar, T(0.8)), T(1.25));
    const T div_u = div * inv_l;
    // Rest switch: the regulariser (the conservative form's P_i term) fades out where the
    // water is at rest, with a flat surface (|u|/c and h |d level/ds| / d both below
    // rest_threshold); there the level-difference form is exactly balanced.
    const T d_i = xsimd::max(T::load_unaligned(d + i0), T(1e-12));
    T departure = xsimd::max(xsimd::abs(pi.u) / xsimd::max(T::load_unaligned(c + i0), T(1e-12)),
                             h_i * xsimd::abs(grad_level) / d_i);
    // At an edge of the water (a one-sided neighbourhood) the regulariser pushes outwards, as
    // pressure into a void. Where the bed a kernel support ahead rises above the level the
    // edge is a shore, not a void: there the regulariser is switched off (the shore holds
    // the water, like a wall). Where the bed ahead lies below the level (a dam-break front) it
    // stays, and such water does not count as at rest either.
    const T edge = (acc.edge + wall.edge) * h_i;
    // Two edge measures. The Shepard sum sum_j V_j W_ij is about 1 inside the water whatever
    // the spacing and about 1/2 at an edge: it decides the diffusion correction (which must
    // stay off at a bore, where spacing changes fast). The one-sidedness of sum_j V_j W'_ij
    // (|edge| about 0.75 for a half-space) reacts to any missing neighbour, even one of small
    // volume: it decides the regulariser and the shore.
    const T shepard = acc.shepard + wall.shepard;
    const T edge_side = xsimd::min(xsimd::max((xsimd::abs(edge) - T(0.05)) / T(0.3), T(0)), T(1));
    // Diffusion correction: on where the Shepard sum says edge, and where the one-sided sum
    // says edge unless the Shepard sum is full (a bore, where spacing changes fast).
    T one_sided = xsimd::max(xsimd::min(xsimd::max((T(0.9) - shepard) / T(0.3), T(0)), T(1)),
                             select(shepard < T(0.97), edge_side, T(0)));
    T regulariser(1);
    const auto at_edge = own && edge_side > T(0);
    if (hybrid && xsimd::any(at_edge)) {  // the bed ahead, particle by particle (few: edges of the water)
      alignas(64) real edge_lanes[simd_width], d_lanes[simd_width], open_lanes[simd_width] = {};
      edge.store_aligned(edge_lanes);
      d_i.store_aligned(d_lanes);
      for (unsigned bits = lane_bits(at_edge); bits != 0; bits &= bits - 1) {
        const unsigned k = static_cast<unsigned>(__builtin_ctz(bits));
        const std::size_t i = i0 + k;
        const auto r = static_cast<std::size_t>(reach[i]);
        const Reach& reach_i = *reaches_[r].reach;
        const real ahead = std::clamp(sg[i] - offset_[r] - std::copysign(2 * h[i], edge_lanes[k]), real(0), reach_i.length());
        open_lanes[k] = std::clamp((level[i] - reach_i.bed(ahead)) / d_lanes[k], real(0), real(1));
      }
      const T open = T::load_aligned(open_lanes);
      departure = select(at_edge, xsimd::max(departure, edge_side * open), departure);
      regulariser = select(at_edge, (T(1) - edge_side) + edge_side * open, regulariser);
    }
    T shore = T(1) - regulariser;
    const auto buffer = own && T::load_unaligned(role + i0) != T(0);
    if (xsimd::any(buffer)) {  // a buffer's far side is no edge of the water
      one_sided = select(buffer, T(0), one_sided);
      shore = select(buffer, T(0), shore);
      regulariser = select(buffer, T(1), regulariser);
      // A giving interface's lane is re-laid every step as a regular row (relay_giving_lane), but
      // its sums are cut at the strip's far end: lbar down to the 0.8 bound against the row's
      // 0.963, a 1 / lbar up to 1.2 times the row's, which held the reach's last metres about
      // 1 mm up (cases/coupled_uniform/README.md). It carries the row's own 1 / lbar. A receiving lane keeps its sums: with the
      // lattice value there the junction's 2D -> 1D level step grew from -0.47 to -0.75 %.
      alignas(64) real inv_lbar_lanes[simd_width];
      inv_lbar.store_aligned(inv_lbar_lanes);
      for (unsigned bits = lane_bits(buffer); bits != 0; bits &= bits - 1) {
        const unsigned k = static_cast<unsigned>(__builtin_ctz(bits));
        const int e = open_end_of(i0 + k);
        if (e < 0) continue;
        const OpenEnd& end = open_ends_[static_cast<std::size_t>(e)];
        if (end.condition->is_interface() && !end.receiving()) inv_lbar_lanes[k] = lattice_inv_lbar_;
      }
      inv_lbar = T::load_aligned(inv_lbar_lanes);
    }
    // Quadratic in the departure: a switch linear in u would turn the O(1) regulariser
    // imbalance at a shoreline into a force proportional to u, i.e. exponential growth of
    // round-off; with the square, round-off (1e-16) stays round-off.
    const T ratio = xsimd::min(departure / T(rest_threshold), T(1));
    const T phi = hybrid ? ratio * ratio * regulariser : T(1);
    store_lanes(one_sided_out, i0, count, one_sided);
    store_lanes(shore_out, i0, count, shore);
    store_lanes(inv_l_out, i0, count, inv_l);
    store_lanes(inv_lbar_out, i0, count, inv_lbar);
    store_lanes(div_out, i0, count, div_u);
    store_lanes(grad_level_out, i0, count, grad_level);
    store_lanes(phi_out, i0, count, phi);
  });
}

void ReachModel::pass_rates() {
  const real* sg = store_.data(f_.sg);
  const real* u = store_.data(f_.u);
  const real* m = store_.data(f_.m);
  const real* A = store_.data(f_.A);
  const real* h = store_.data(f_.h);
  const real* c = store_.data(f_.c);
  const real* level = store_.data(f_.level);
  const real* zb = store_.data(f_.zb);
  const real* P = store_.data(f_.P);
  const real* phi = store_.data(f_.phi);
  const real* B = store_.data(f_.B);
  const real* inv_l = store_.data(f_.inv_l);
  const real* inv_lbar = store_.data(f_.inv_lbar);
  const real* div = store_.data(f_.div);
  const real* grad_level = store_.data(f_.grad_level);
  const real* one_sided = store_.data(f_.one_sided);
  const real* shore = store_.data(f_.shore);
  real* dAdt = store_.data(f_.dAdt);
  real* dudt = store_.data(f_.dudt);
  const real g = config_.gravity, alpha = config_.alpha, beta = config_.beta;
  GhostSums<RateSums<real>>& ghost = scratch_->ghost_rates;
  ghost.start(store_.size());
  for_each_wall_pair([&](ParticleIndex i, ParticleIndex j, real wall) {
    // A mirrored ghost's surface slope is mirrored too.
    const ParticleI<real> pi{sg[i], u[i], A[i], h[i], 1 / h[i], c[i], level[i], zb[i], P[i], phi[i], B[i],
                             inv_l[i], inv_lbar[i], grad_level[i], one_sided[i], shore[i]};
    rate_pair(ghost.write(i), pi, 2 * wall - sg[j], -u[j], m[j], A[j], h[j], c[j], level[j], zb[j], P[j], B[j],
              inv_lbar[j], -grad_level[j], one_sided[j], shore[j], g, alpha, beta, true);
  });
  const std::size_t binned = scratch_->binned, padded = store_.padded_size();
  parallel_for_blocks_1d(binned, scratch_->candidates_begin.data(), scratch_->candidates_end.data(),
                         [&](std::size_t i0, std::size_t count, std::ptrdiff_t k_lo, std::ptrdiff_t k_hi) {
    using T = real_batch;
    const auto own_at = [&](const real* p) { return T::load_unaligned(p + i0); };
    const T h_i = own_at(h);
    const ParticleI<T> pi{own_at(sg),  own_at(u),    own_at(A),        h_i,          T(1) / h_i,       own_at(c),
                          own_at(level), own_at(zb), own_at(P),        own_at(phi),  own_at(B),        own_at(inv_l),
                          own_at(inv_lbar), own_at(grad_level), own_at(one_sided), own_at(shore)};
    RateSums<T> acc;
    for_each_offset_within_1d(i0, count, k_lo, k_hi, binned, padded, sg, h, Kernel::support,
                              [&](std::ptrdiff_t j0, const auto& lanes) {
      const auto at = [&](const real* p) { return load_shifted(p, j0, binned, padded); };
      rate_pair(acc, pi, at(sg), at(u), at(m), at(A), at(h), at(c), at(level), at(zb), at(P), at(B), at(inv_lbar),
                at(grad_level), at(one_sided), at(shore), g, alpha, beta, lanes);
    });
    const RateSums<T> wall = ghost_lanes(ghost, i0, count);
    // Continuity DA/Dt = -A du/ds with the renormalised divergence: the relative change of A
    // follows the relative change of the particle spacing (MODEL.md trap b). Near a shore the
    // diffusion's linear part comes out in full (see rate_pair).
    const T zone = xsimd::max(pi.shore, xsimd::max(acc.shore_zone, wall.shore_zone));
    store_lanes(dAdt, i0, count, -pi.A * own_at(div) + acc.diffusion + wall.diffusion -
                                     zone * (acc.diffusion_linear + wall.diffusion_linear));
    // At a shore the level term is -g times i's renormalised surface slope, exact for a planar
    // surface even one-sided (Bonet & Lok 1999), so the edge moves with the water body.
    store_lanes(dudt, i0, count, acc.du + wall.du - pi.shore * T(g) * pi.grad_level);
  });
}

void ReachModel::summation_area() {
  // A_i = sum_j m_j W(s_ij, h_i) with h_i = h_factor m_i / A_i: Newton on h_i.
  const real* sg = store_.data(f_.sg);
  const real* m = store_.data(f_.m);
  real* A = store_.data(f_.A);
  real* h = store_.data(f_.h);
  const real h_limit = std::min(h_cap_, search_.h_limit());
  const real eta = config_.h_factor;
  const std::size_t n = store_.size();
  std::vector<std::uint8_t> converged(n, 0);
  for (int iteration = 0; iteration < config_.summation_iterations; ++iteration) {
    std::vector<real> sum(n, 0), dsum(n, 0);
    for_each_wall_pair([&](ParticleIndex i, ParticleIndex j, real wall) {
      const real ar = std::abs(sg[i] - (2 * wall - sg[j]));
      sum[i] += m[j] * Kernel::value(ar, 1 / h[i]);
      dsum[i] += m[j] * Kernel::h_derivative(ar, 1 / h[i]);
    });
    std::atomic<std::size_t> remaining{0};
    parallel_for_particles(search_.grid(), [&](ParticleIndex i, std::span<const IndexRange> candidates) {
      if (converged[i]) return;
      real w = sum[i], dw = dsum[i];
      const real inv_h = 1 / h[i];
      for_each_candidate<real>(candidates, [&](std::size_t j, bool) {
        const real ar = std::abs(sg[i] - sg[j]);
        w += m[j] * Kernel::value(ar, inv_h);
        dw += m[j] * Kernel::h_derivative(ar, inv_h);
      });
      // f(h) = w(h) - eta m / h; f'(h) = dw/dh + eta m / h^2.
      const real f = w - eta * m[i] / h[i];
      const real df = dw + eta * m[i] / (h[i] * h[i]);
      real h_new = h[i] - f / df;
      h_new = std::clamp(h_new, 0.5 * h[i], 2 * h[i]);
      bool capped = false;
      if (h_new >= h_limit) {
        h_new = h_limit;
        capped = true;
      }
      const bool done = std::abs(h_new - h[i]) <= config_.summation_tolerance * h[i] || capped;
      h[i] = h_new;
      A[i] = capped ? w : eta * m[i] / h_new;
      if (done) converged[i] = 1;
      else remaining.fetch_add(1, std::memory_order_relaxed);
    });
    if (remaining.load() == 0) break;
  }
  // Final area from the converged h (summation at the final h).
  std::vector<real> sum(n, 0);
  for_each_wall_pair([&](ParticleIndex i, ParticleIndex j, real wall) {
    sum[i] += m[j] * Kernel::value(std::abs(sg[i] - (2 * wall - sg[j])), 1 / h[i]);
  });
  parallel_for_particles(search_.grid(), [&](ParticleIndex i, std::span<const IndexRange> candidates) {
    real w = sum[i];
    const real inv_h = 1 / h[i];
    for_each_candidate<real>(candidates, [&](std::size_t j, bool) { w += m[j] * Kernel::value(std::abs(sg[i] - sg[j]), inv_h); });
    A[i] = w;
  });
}

void ReachModel::derive_for_rates() {
  if (config_.depth_by_summation) {
    summation_area();
    apply_boundary_states();  // buffer particles keep the boundary's area
  }
  derive_particle_state();
}

void ReachModel::pair_rates() {
  pass_kernel_moments();
  pass_rates();
}

void ReachModel::compute_rates() {
  derive_for_rates();
  pair_rates();
}

void ReachModel::initialise() {
  search_.request_resort();
  update_neighbours(0);
  if (!open_ends_.empty()) {
    derive_particle_state();  // depths for the boundaries' interior samples
    update_open_boundaries(0);
    update_neighbours(0);
  }
  compute_rates();
}

namespace {

/// Manning's friction factor g n^2 |u| / R^(4/3) (the semi-implicit drag's rate), zero on a
/// frictionless bed.
inline real_batch manning_rate(const real_batch& g, const real_batch& n, const real_batch& u, const real_batch& radius) noexcept {
  const real_batch rate = g * n * n * xsimd::abs(u) / xsimd::pow(xsimd::max(radius, real_batch(1e-12)), real_batch(4.0 / 3.0));
  return select(n == real_batch(0), real_batch(0), rate);
}

}  // namespace

void ReachModel::predict(real dt) {
  // A batch of particles at a time (the friction's power, scalar, was 5.6 % of a reach's
  // profile; xsimd's pow is within 2 ulp of std::pow). Lanes past the store are not written.
  using T = real_batch;
  const std::size_t n = store_.size();
  const T half(0.5 * dt), g(config_.gravity);
  const bool continuity = !config_.depth_by_summation;
  real *sg = store_.data(f_.sg), *u = store_.data(f_.u), *A = store_.data(f_.A);
  real *sg0 = store_.data(f_.sg0), *u0 = store_.data(f_.u0), *A0 = store_.data(f_.A0);
  const real *dudt = store_.data(f_.dudt), *dAdt = store_.data(f_.dAdt);
  const real *n_manning = store_.data(f_.manning), *radius = store_.data(f_.radius);
  const real* role = store_.data(f_.role);
  parallel_for_batches(n, [&](std::size_t i) {
    const auto valid = lanes_before<T>(i, n);
    const auto water = valid && T::load_aligned(role + i) == T(0);  // a buffer's state holds; it only moves
    const T sgs = T::load_aligned(sg + i), us = T::load_aligned(u + i), As = T::load_aligned(A + i);
    select(valid, sgs, T::load_aligned(sg0 + i)).store_aligned(sg0 + i);
    select(valid, us, T::load_aligned(u0 + i)).store_aligned(u0 + i);
    select(valid, As, T::load_aligned(A0 + i)).store_aligned(A0 + i);
    select(valid, sgs + half * us, sgs).store_aligned(sg + i);
    const T friction = manning_rate(g, T::load_aligned(n_manning + i), us, T::load_aligned(radius + i));
    select(water, (us + half * T::load_aligned(dudt + i)) / (1 + half * friction), us).store_aligned(u + i);
    if (continuity) select(water, As * xsimd::exp(half * T::load_aligned(dAdt + i) / As), As).store_aligned(A + i);
  });
  reflect_at_walls();
}

void ReachModel::correct(real dt) {
  // Positions with the mean of the old and new velocity: with the half-step predictor this is
  // position Verlet (drift-kick-drift), symplectic and stable for oscillations with
  // omega dt < 2, where the explicit midpoint rule amplifies every undamped mode.
  using T = real_batch;
  const std::size_t n = store_.size();
  const T step(dt), g(config_.gravity);
  const bool continuity = !config_.depth_by_summation;
  real *sg = store_.data(f_.sg), *u = store_.data(f_.u), *A = store_.data(f_.A);
  const real *sg0 = store_.data(f_.sg0), *u0 = store_.data(f_.u0), *A0 = store_.data(f_.A0);
  const real *dudt = store_.data(f_.dudt), *dAdt = store_.data(f_.dAdt);
  const real *n_manning = store_.data(f_.manning), *radius = store_.data(f_.radius);
  const real* role = store_.data(f_.role);
  parallel_for_batches(n, [&](std::size_t i) {
    const auto valid = lanes_before<T>(i, n);
    const auto water = valid && T::load_aligned(role + i) == T(0);
    const T sgs = T::load_aligned(sg + i), u_half = T::load_aligned(u + i), As = T::load_aligned(A + i);
    const T sgs0 = T::load_aligned(sg0 + i), us0 = T::load_aligned(u0 + i);
    const T friction = manning_rate(g, T::load_aligned(n_manning + i), u_half, T::load_aligned(radius + i));
    const T u_new = (us0 + step * T::load_aligned(dudt + i)) / (1 + step * friction);
    select(water, u_new, u_half).store_aligned(u + i);
    // A buffer moves with its held velocity.
    select(water, sgs0 + T(0.5) * step * (us0 + u_new), select(valid, sgs0 + step * us0, sgs)).store_aligned(sg + i);
    if (continuity) select(water, T::load_aligned(A0 + i) * xsimd::exp(step * T::load_aligned(dAdt + i) / As), As).store_aligned(A + i);
  });
  reflect_at_walls();
}

void ReachModel::reflect_at_walls() {
  // Ghosts repel approaching particles; one that still crosses a wall in a step is mirrored
  // back with its velocity reversed (elastic), so no volume leaves a closed reach.
  const std::size_t n = store_.size();
  real *sg = store_.data(f_.sg), *u = store_.data(f_.u);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = reach_of(i);
    const real lo = wall_position(r, true), hi = wall_position(r, false);
    if (sg[i] < lo && is_wall(r, true)) {
      sg[i] = 2 * lo - sg[i];
      u[i] = std::abs(u[i]);
    } else if (sg[i] > hi && is_wall(r, false)) {
      sg[i] = 2 * hi - sg[i];
      u[i] = -std::abs(u[i]);
    }
  }
}

StageSpec ReachModel::stage(sim::StepPhase phase, const sim::StepContext& context) {
  sim::StepBodies bodies;
  bodies.neighbours = [this](const sim::StepContext& step) {
    update_open_boundaries(step.time);
    real umax = 0;
    for (std::size_t i = 0; i < store_.size(); ++i) umax = std::max(umax, std::abs(store_.data(f_.u)[i]));
    update_neighbours(1.5 * umax * step.dt);
  };
  bodies.predict = [this](const sim::StepContext& step) { predict(step.dt); };
  bodies.derive = [this](const sim::StepContext&) { derive_for_rates(); };
  bodies.rates = [this](const sim::StepContext&) { pair_rates(); };
  bodies.correct = [this](const sim::StepContext& step) { correct(step.dt); };
  return sim::model_stage(key(), phase, context, bodies);
}

void ReachModel::step(real dt) {
  sim::run_step(*this, step_time_, dt);
  step_time_ += dt;
}

real ReachModel::stable_dt(real cfl) const {
  const std::size_t n = store_.size();
  const real *h = store_.data(f_.h), *u = store_.data(f_.u), *c = store_.data(f_.c);
  const real *A = store_.data(f_.A), *dAdt = store_.data(f_.dAdt);
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 4096), std::numeric_limits<real>::infinity(),
      [&](const tbb::blocked_range<std::size_t>& range, real dt) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          dt = std::min(dt, cfl * h[i] / (std::abs(u[i]) + c[i] + 1e-300));
          // Positivity (Chang, Chang & Garcia 2021): the area may shrink by at most half in a step.
          if (dAdt[i] < 0) dt = std::min(dt, 0.5 * A[i] / -dAdt[i]);
        }
        return dt;
      },
      [](real a, real b) { return std::min(a, b); });
}

std::string ReachModel::describe_limiting_particle(real cfl) const {
  const std::size_t n = store_.size();
  real best = std::numeric_limits<real>::infinity();
  std::size_t arg = 0;
  for (std::size_t i = 0; i < n; ++i) {
    real dt = cfl * store_.data(f_.h)[i] / (std::abs(store_.data(f_.u)[i]) + store_.data(f_.c)[i] + 1e-300);
    if (store_.data(f_.dAdt)[i] < 0) dt = std::min(dt, 0.5 * store_.data(f_.A)[i] / -store_.data(f_.dAdt)[i]);
    if (dt < best) {
      best = dt;
      arg = i;
    }
  }
  if (n == 0) return "no 1D particles";
  const std::size_t r = reach_of(arg);
  const real s = store_.data(f_.sg)[arg] - offset_[r];
  const auto xy = reaches_[r].reach->position(s);
  std::ostringstream out;
  out << "1D particle id " << store_.ids()[arg] << " (reach '" << reaches_[r].reach->name() << "', s = " << s
      << " m, x = " << xy[0] << " m, y = " << xy[1] << " m; A = " << store_.data(f_.A)[arg]
      << " m^2, u = " << store_.data(f_.u)[arg] << " m/s, h = " << store_.data(f_.h)[arg] << " m) limits dt to " << best
      << " s";
  return out.str();
}

void ReachModel::check_health(real time) const {
  const std::size_t n = store_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const real A = store_.data(f_.A)[i], u = store_.data(f_.u)[i], sg = store_.data(f_.sg)[i];
    if (std::isfinite(A) && A > 0 && std::isfinite(u) && std::isfinite(sg)) continue;
    const std::size_t r = reach_of(i);
    const real s = sg - offset_[r];
    const auto xy = reaches_[r].reach->position(s);
    std::ostringstream out;
    out << "numerical failure at t = " << time << " s: 1D particle id " << store_.ids()[i] << " on reach '"
        << reaches_[r].reach->name() << "' at s = " << s << " m (x = " << xy[0] << " m, y = " << xy[1]
        << " m) has " << (!std::isfinite(A) || !std::isfinite(u) || !std::isfinite(sg) ? "a non-finite state"
                                                                                          : "a non-positive area")
        << ": A = " << A << " m^2, u = " << u << " m/s";
    throw NumericalFailure(out.str());
  }
}

void ReachModel::refresh_output_fields() {
  const std::size_t n = store_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = reach_of(i);
    const real s = store_.data(f_.sg)[i] - offset_[r];
    const auto xy = reaches_[r].reach->position(s);
    store_.data(f_.s)[i] = s;
    store_.data(f_.x)[i] = xy[0];
    store_.data(f_.y)[i] = xy[1];
    store_.data(f_.Q)[i] = store_.data(f_.A)[i] * store_.data(f_.u)[i];
  }
}

real ReachModel::stored_volume() const {
  // Volume is carried by the water particles: sum of m (constant per particle); buffer
  // particles are outside the reaches and counted when they cross an end.
  real total = 0;
  const real *m = store_.data(f_.m), *role = store_.data(f_.role);
  for (std::size_t i = 0; i < store_.size(); ++i)
    if (role[i] == 0) total += m[i];
  // Received at an interface and not yet entered (less than one particle per end).
  for (const OpenEnd& end : open_ends_)
    if (end.condition->is_interface()) total += end.port.pending();
  return total;
}


sim::ProbeColumns ReachModel::probe_columns() const {
  return {{"d", "level", "u", "A", "Q", "zb"}, {"m", "m", "m/s", "m^2", "m^3/s", "m"}};
}

std::vector<real> ReachModel::sample(const sim::ProbePoint& point) const {
  // Normalised kernel sum (Shepard): f(s) = sum_j V_j f_j W(s - s_j, h_j) / sum_j V_j W.
  const std::size_t r = reach_index(point.reach);
  const Reach& reach = *reaches_[r].reach;
  const real sg = offset_[r] + point.s;
  const CellGrid& grid = search_.grid();
  const real zb = reach.bed(point.s);
  std::vector<real> dry{0, zb, 0, 0, 0, zb};
  if (store_.size() == 0) return dry;
  std::int64_t cx, cy;
  grid.cell_coordinates(sg, 0, cx, cy);
  const real *s = store_.data(f_.sg), *m = store_.data(f_.m), *A = store_.data(f_.A), *h = store_.data(f_.h);
  const real *u = store_.data(f_.u), *d = store_.data(f_.d), *level = store_.data(f_.level);
  real weight = 0, wd = 0, wl = 0, wu = 0, wa = 0, wq = 0;
  for (std::int64_t dx = -2; dx <= 2; ++dx) {
    const std::size_t cell = grid.find_cell(grid.key_of_cell(cx + dx, 0));
    if (cell >= grid.cell_count()) continue;
    const IndexRange range = grid.cell(cell);
    for (ParticleIndex j = range.begin; j < range.end; ++j) {
      if (reach_of(j) != r) continue;
      const real w = m[j] / A[j] * Kernel::value(std::abs(sg - s[j]), 1 / h[j]);
      weight += w;
      wd += w * d[j];
      wl += w * level[j];
      wu += w * u[j];
      wa += w * A[j];
      wq += w * A[j] * u[j];
    }
  }
  // Below a third of a full neighbourhood the point is taken as dry (beyond a shoreline).
  if (weight < 0.3) return dry;
  return {wd / weight, wl / weight, wu / weight, wa / weight, wq / weight, zb};
}

const ReachModel::OpenEnd* ReachModel::find_interface(const std::string& name) const noexcept {
  for (const OpenEnd& end : open_ends_)
    if (end.condition->is_interface() && end.condition->name == name) return &end;
  return nullptr;
}

couple::Port* ReachModel::interface_port(const std::string& name) {
  const OpenEnd* end = find_interface(name);
  return end ? &open_ends_[static_cast<std::size_t>(end - open_ends_.data())].port : nullptr;
}

std::vector<couple::PortState> ReachModel::sample_inside(const std::string& name, std::span<const real> inside) const {
  const OpenEnd* end = find_interface(name);
  if (!end) throw std::logic_error("1D model: no interface named '" + name + "'");
  const Reach& reach = *reaches_[end->reach].reach;
  std::vector<couple::PortState> out;
  out.reserve(inside.size());
  for (real distance : inside) {
    // probe_columns(): d, level, u, A, Q, zb
    const std::vector<real> v = sample({reach.name(), end->upstream ? distance : reach.length() - distance});
    out.push_back({v[3], v[1], end->upstream ? -v[2] : v[2]});
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Open ends (header: buffer particles, conversions, ledger).

real ReachModel::bed_at(std::size_t r, const SectionBlend& blend, real s) const noexcept {
  const Reach& reach = *reaches_[r].reach;
  if (s < 0) return reach.bed(0) + s * end_bed_slope_[r][0];
  if (s > reach.length()) return reach.bed(reach.length()) + (s - reach.length()) * end_bed_slope_[r][1];
  return reach.bed(blend, s);
}

int ReachModel::open_end_of(std::size_t i) const noexcept {
  const std::size_t r = reach_of(i);
  const real s = store_.data(f_.sg)[i] - offset_[r];
  if (s < 0) return end_index_[r][0];
  if (s > reaches_[r].reach->length()) return end_index_[r][1];
  return -1;
}

void ReachModel::set_boundary_state(OpenEnd& end, real time, real elapsed) const {
  const std::size_t r = end.reach;
  const Reach& reach = *reaches_[r].reach;
  const StationSeries& sections = reach.sections();
  const real s_end = end.upstream ? 0 : reach.length();
  const real line = offset_[r] + s_end;
  const real inward = end.upstream ? 1 : -1;  // direction of +s into the reach; outward normal -inward
  // Interior state next to the end: Shepard sum over the water particles inside (normalised).
  const IndexRange zone = wall_zone(r, end.upstream);
  const real *sg = store_.data(f_.sg), *m = store_.data(f_.m), *A = store_.data(f_.A), *h = store_.data(f_.h);
  const real *u = store_.data(f_.u), *d = store_.data(f_.d), *role = store_.data(f_.role);
  real weight = 0, wd = 0, wu = 0, h_near = config_.h_factor * reaches_[r].spacing;
  // Sampled one smoothing length inside: at the line itself the last particle to enter
  // dominates the one-sided sum and feeds the boundary state straight back (inlet noise, and
  // with it a drift of the particles' area from their spacing of several per cent).
  const real probe = line + inward * h_near;
  for (ParticleIndex j = zone.begin; j < zone.end; ++j) {
    if (role[j] != 0 || reach_of(j) != r || inward * (sg[j] - line) < 0) continue;
    const real w = m[j] / A[j] * Kernel::value(std::abs(sg[j] - probe), 1 / h[j]);
    if (w > 0) h_near = std::max(h_near, h[j]);
    weight += w;
    wd += w * d[j];
    wu += w * u[j];
  }
  // A one-sided full neighbourhood weighs about 1/2; much less is a dry end.
  const bool wet = weight > 0.15;
  const boundary::State interior{wet ? wd / weight : real(0), wet ? -inward * wu / weight : real(0)};
  const SectionBlend blend = sections.blend_at(s_end);
  const boundary::Section section{[&sections, blend](real e) { return sections.area(blend, e); },
                                  [&sections, blend](real e) { return std::max(sections.top_width(blend, e), real(1e-12)); },
                                  [&sections, blend](real e) { return sections.hydraulic_radius(blend, e); }};
  const real zb = reach.bed(blend, s_end);
  // Deep enough for the largest kernel support that reaches across the line.
  end.buffer_depth = 2 * std::max(h_near, config_.h_factor * reaches_[r].spacing) + reaches_[r].spacing;
  if (end.condition->is_interface()) {  // the other model's state at the line (the coupler's stations)
    end.port.buffer_depth = end.buffer_depth;
    const couple::PortState p = end.port.at(0);
    // Moved towards where the two sides' Riemann invariants meet (couple/characteristic_hand_over.hpp).
    end.port.set_hand_over(time, interior, zb, config_.gravity);
    const couple::HandOverCorrection& c = end.port.hand_over;
    end.area = std::max(corrected_area(end, sections, blend, p, c, zb), real(0));
    end.level = p.level + c.level;
    end.depth = std::max(end.level - zb, real(0));
    end.velocity = -inward * end.port.line_velocity();
    return;
  }
  const boundary::State b = end.condition->state(time, elapsed, section, zb, interior, config_.gravity, end.memory);
  end.depth = b.depth;
  end.area = b.depth > 0 ? sections.area(blend, b.depth) : 0;
  end.velocity = -inward * b.normal_velocity;
  end.level = zb + b.depth;
}

real ReachModel::corrected_area(const OpenEnd& end, const StationSeries& sections, const SectionBlend& blend,
                                const couple::PortState& p, const couple::HandOverCorrection& c, real bed) noexcept {
  // The port's level is this side's equivalent (the other side's momentum excess added,
  // couple/port.hpp); its area is the other model's, so the area takes both.
  return p.area + sections.top_width(blend, std::max(p.level - bed, real(0))) * (c.level + end.port.level_offset());
}

void ReachModel::set_buffer_state(const OpenEnd& end, std::size_t i) noexcept {
  real *A = store_.data(f_.A), *u = store_.data(f_.u);
  A[i] = end.area;
  u[i] = end.velocity;
  if (end.condition->is_interface()) {
    // Interface buffers carry the other model's state where they sit (the overlap of the two),
    // moved by the hand-over correction worked out where each sits: from the own water that
    // has reached it (couple/outgoing_history.hpp; at the line's correction the 1D -> 2D
    // reflection of cases/coupled_dambreak was 4.5 %, with this 2.2 %).
    const Reach& reach = *reaches_[end.reach].reach;
    const real s = store_.data(f_.sg)[i] - offset_[end.reach];
    const real beyond = end.upstream ? -s : s - reach.length();
    const couple::PortState p = end.port.at(beyond);
    if (p.area > 0) {
      const StationSeries& sections = reach.sections();
      const SectionBlend blend = sections.blend_at(end.upstream ? 0 : reach.length());
      const real bed = bed_at(end.reach, blend, s);
      const couple::HandOverCorrection c = end.port.hand_over_at(beyond, p, bed, config_.gravity);
      A[i] = std::max(corrected_area(end, sections, blend, p, c, bed), real(1e-3) * p.area);
      u[i] = (end.upstream ? -1 : 1) * (p.outward_velocity + c.outward_velocity);
    }
  }
  store_.data(f_.h)[i] = std::min(std::max(config_.h_factor * store_.data(f_.m)[i] / A[i], h_floor_[end.reach]), h_cap_);
}

const std::vector<std::size_t>& ReachModel::apply_boundary_states(bool interfaces_only) {
  std::vector<std::size_t>& applied = applied_buffers_;
  applied.clear();
  if (open_ends_.empty()) return applied;
  const std::size_t n = store_.size();
  const real* role = store_.data(f_.role);
  for (std::size_t i = 0; i < n; ++i) {
    if (role[i] == 0 || store_.is_marked(i)) continue;
    const int e = open_end_of(i);
    if (e < 0) continue;
    const OpenEnd& end = open_ends_[static_cast<std::size_t>(e)];
    if (!(end.area > 0) || (interfaces_only && !end.condition->is_interface())) continue;
    set_buffer_state(end, i);
    applied.push_back(i);
  }
  return applied;
}

void ReachModel::refresh_interface_buffers(real time) {
  bool any = false;
  for (OpenEnd& end : open_ends_)
    if (end.condition->is_interface()) {
      set_boundary_state(end, time, 0);
      any = true;
    }
  if (any) derive_particle_state(apply_boundary_states(true));
}

void ReachModel::update_open_boundaries(real time) {
  if (open_ends_.empty()) return;
  std::vector<real> elapsed(open_ends_.size());
  for (std::size_t e = 0; e < open_ends_.size(); ++e) {
    elapsed[e] = time - open_ends_[e].time;
    open_ends_[e].time = time;
    set_boundary_state(open_ends_[e], time, elapsed[e]);
  }
  const std::size_t n = store_.size();
  real *role = store_.data(f_.role), *sg = store_.data(f_.sg);
  const real* m = store_.data(f_.m);
  // Per end: its buffer particles with their distance beyond the end (-1: crossed inside).
  std::vector<std::vector<std::pair<real, ParticleIndex>>> lanes(open_ends_.size());
  std::vector<real> given_now(open_ends_.size(), 0);  // interfaces: volume given in this step
  // Per open end: the water particle nearest it inside (distance, index), for an interface's
  // in_transit (couple::Port).
  std::vector<std::pair<real, ParticleIndex>> nearest(open_ends_.size(), {std::numeric_limits<real>::infinity(), 0});
  for (std::size_t i = 0; i < n; ++i) {
    if (store_.is_marked(i)) continue;
    const std::size_t r = reach_of(i);
    const real s = sg[i] - offset_[r], length = reaches_[r].reach->length();
    const int e = open_end_of(i);
    if (role[i] == 0 && e < 0) {
      for (int k = 0; k < 2; ++k) {
        const int end_k = end_index_[r][static_cast<std::size_t>(k)];
        if (end_k < 0) continue;
        const real inside = k == 0 ? s : length - s;
        auto& best = nearest[static_cast<std::size_t>(end_k)];
        if (inside < best.first) best = {inside, static_cast<ParticleIndex>(i)};
      }
    }
    if (role[i] == 0) {
      if (e < 0) continue;
      role[i] = 1;  // water that crossed an open end leaves the reach here
      --water_count_;
      OpenEnd& end = open_ends_[static_cast<std::size_t>(e)];
      (end.condition->is_interface() ? end.port.given : end.outflow) += m[i];
      if (end.condition->is_interface()) given_now[static_cast<std::size_t>(e)] += m[i];
    }
    // A buffer particle inside the reach came from the nearer end.
    const int lane = e >= 0 ? e : end_index_[r][s < 0.5 * length ? 0 : 1];
    if (lane < 0) continue;
    const real beyond = e < 0 ? -1 : open_ends_[static_cast<std::size_t>(e)].upstream ? -s : s - length;
    lanes[static_cast<std::size_t>(lane)].emplace_back(beyond, static_cast<ParticleIndex>(i));
  }
  for (std::size_t e = 0; e < open_ends_.size(); ++e) {
    OpenEnd& end = open_ends_[e];
    const ReachSetup& setup = reaches_[end.reach];
    const real length = setup.reach->length(), spacing = setup.spacing;
    end.port.lump = std::max(end.port.lump, given_now[e]);
    if (end.condition->is_interface() && std::isfinite(nearest[e].first)) {
      // Its water nearest the line: the share past it of a particle m / A long (couple::Port).
      const ParticleIndex i = nearest[e].second;
      const real particle_length = m[i] / store_.data(f_.A)[i];
      end.port.in_transit = couple::in_transit_share(m[i], nearest[e].first, particle_length);
    }
    std::vector<std::pair<real, ParticleIndex>>& lane = lanes[e];
    std::sort(lane.begin(), lane.end());
    std::vector<real> beyond(lane.size());
    for (std::size_t k = 0; k < lane.size(); ++k) beyond[k] = lane[k].first;
    const real inward_speed = end.inward_speed();
    // An interface receives through a conveyor fed by the volume the other model gave.
    const bool receiving = end.receiving();
    const bool conveyor = end.condition->imposes_inflow() || receiving;
    boundary::Conveyor::Plan plan;
    real volume = end.area * spacing;
    if (receiving) {
      // An end that starts receiving continues its water's row (Conveyor::start_receiving).
      end.port.fed += end.conveyor.start_receiving(nearest[e].first, end.area, spacing);
      const real taken = end.port.take(end.area * inward_speed * elapsed[e], elapsed[e], end.port.relaxation_time(inward_speed));
      plan = end.conveyor.advance_fed(beyond, end.area, taken, end.buffer_depth, spacing);
      volume = end.conveyor.particle_volume();
    } else if (conveyor) {
      plan = end.conveyor.advance(beyond, end.area, inward_speed, elapsed[e], end.buffer_depth, spacing);
      volume = end.conveyor.particle_volume();
    } else if (end.condition->is_interface()) {
      end.conveyor.stop_receiving();
      // Giving: re-laid at the other model's density, what drifted back in dropped.
      std::vector<real> volumes(lane.size());
      for (std::size_t k = 0; k < lane.size(); ++k) volumes[k] = m[lane[k].second];
      plan = boundary::relay_giving_lane(beyond, volumes, end.area, end.buffer_depth, spacing);
    } else {
      // Stage, rating, free: buffer that crossed in enters, buffer beyond the strip goes; where
      // the boundary velocity points inwards, or the buffer is empty, it is filled up.
      plan = boundary::keep_lane(beyond, end.area > 0 ? end.buffer_depth : real(-1), spacing,
                                 inward_speed > 0 ? boundary::Refill::always : boundary::Refill::when_empty);
    }
    for (std::size_t k = 0; k < plan.dropped; ++k) store_.mark_for_removal(lane[k].second);
    const std::size_t passed = plan.dropped + plan.entered;  // lane particles that leave the lane
    for (std::size_t k = plan.dropped; k < passed; ++k) {
      const ParticleIndex i = lane[k].second;
      role[i] = 0;  // crosses the end: water, counted at the line
      ++water_count_;
      if (receiving) {
        store_.data(f_.m)[i] = volume;  // exactly one conveyor volume per entry (Conveyor::advance_fed)
        end.port.entered += volume;
      } else {
        end.inflow += m[i];
      }
      if (lane[k].first >= 0) {  // a conveyor's kinematics left it a hair short of the line
        const real inside = 1e-6 * spacing;
        sg[i] = offset_[end.reach] + (end.upstream ? inside : length - inside);
      }
    }
    for (std::size_t k = passed + plan.kept; k < lane.size(); ++k) store_.mark_for_removal(lane[k].second);
    const std::size_t created = plan.positions.size() - plan.kept;
    const std::size_t first = created ? store_.append(created) : store_.size();
    role = store_.data(f_.role);
    sg = store_.data(f_.sg);
    m = store_.data(f_.m);
    for (std::size_t k = 0; k < plan.positions.size(); ++k) {
      const bool fresh = k >= plan.kept;
      const std::size_t i = fresh ? first + (k - plan.kept) : lane[passed + k].second;
      if (fresh) {
        store_.data(f_.m)[i] = volume;
        store_.data(f_.reach)[i] = static_cast<real>(end.reach);
        role[i] = 1;
        store_.data(f_.manning)[i] = setup.manning;
        store_.data(f_.inv_l)[i] = 1;
        store_.data(f_.inv_lbar)[i] = 1;
      }
      if (fresh || conveyor || end.condition->is_interface())  // conveyors and interfaces re-lay their particles; other lanes keep them where they moved
        sg[i] = offset_[end.reach] + (end.upstream ? -plan.positions[k] : length + plan.positions[k]);
      if (receiving) store_.data(f_.m)[i] = volume;
      set_buffer_state(end, i);
    }
  }
}

sim::BoundaryTotals ReachModel::boundary_totals() const {
  sim::BoundaryTotals totals;
  for (const OpenEnd& end : open_ends_) {
    totals.inflow += end.inflow;
    totals.outflow += end.outflow;
    if (end.condition->is_interface()) totals.exchange += end.port.exchange();
  }
  return totals;
}

std::vector<sim::BoundarySample> ReachModel::boundary_samples() const {
  std::vector<sim::BoundarySample> samples;
  for (const OpenEnd& end : open_ends_)
    samples.push_back({end.condition->name, end.depth, end.level,
                       end.area * (end.upstream ? end.velocity : -end.velocity),
                       end.condition->is_interface() ? end.port.entered : end.inflow, end.condition->is_interface() ? end.port.given : end.outflow});
  return samples;
}

}  // namespace sphswe::swe1d

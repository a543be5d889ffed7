// Particle store: alignment, padding sentinels, append/remove without holes, permutation of
// every carried field with the ids (scratch left, NaN under debug checks), id -> index.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>

#include "sphswe/core/particle_store.hpp"

using namespace sphswe;

namespace {
FieldRegistry make_registry() {
  FieldRegistry r;
  r.add({"x", "m", "position x", FieldAccess::hot, 1e30});
  r.add({"y", "m", "position y", FieldAccess::hot, 1e30});
  r.add({"m", "m^3", "volume carried", FieldAccess::hot, 0});
  r.add({"zb", "m", "bed elevation", FieldAccess::cold, -7});
  return r;
}
}  // namespace

TEST_CASE("fields are 64-byte aligned and padded with sentinels") {
  ParticleStore store("particles2d", make_registry());
  store.append(13);
  const FieldId x = store.registry().require("x"), zb = store.registry().require("zb");
  for (FieldId f = 0; f < store.registry().size(); ++f)
    CHECK(reinterpret_cast<std::uintptr_t>(store.data(f)) % 64 == 0);
  CHECK(store.padded_size() % simd_width == 0);
  CHECK(store.capacity() >= store.padded_size());
  for (std::size_t k = 0; k < store.padded_size(); ++k) {
    CHECK(store.data(x)[k] == 1e30);  // new particles start at the padding value
    CHECK(store.data(zb)[k] == -7);
  }
  CHECK_THROWS_AS(store.registry().require("nope"), std::logic_error);
}

TEST_CASE("append, mark and remove keep fields and ids together") {
  ParticleStore store("particles2d", make_registry());
  const FieldId x = store.registry().require("x"), zb = store.registry().require("zb");
  const std::size_t first = store.append(1000);
  CHECK(first == 0);
  for (std::size_t k = 0; k < store.size(); ++k) {
    store.data(x)[k] = static_cast<real>(store.ids()[k]);
    store.data(zb)[k] = -static_cast<real>(store.ids()[k]);
  }
  for (std::size_t k = 0; k < 1000; k += 3) store.mark_for_removal(k);
  CHECK(store.marked_count() == 334);
  store.remove_marked();
  CHECK(store.size() == 666);
  for (std::size_t k = 0; k < store.size(); ++k) {
    CHECK(store.ids()[k] % 3 != 0);
    CHECK(store.data(x)[k] == static_cast<real>(store.ids()[k]));
    CHECK(store.data(zb)[k] == -static_cast<real>(store.ids()[k]));
  }
  CHECK(store.data(x)[store.size()] == 1e30);  // padding restored behind the last particle
  // Fresh ids are never reused; growth keeps old values.
  const std::size_t more = store.append(5000);
  CHECK(more == 666);
  CHECK(store.ids()[more] == 1000);
  CHECK(store.data(x)[665] == static_cast<real>(store.ids()[665]));
  CHECK(!store.index_of(3).has_value());
  CHECK(store.index_of(1000).value() == 666);
}

TEST_CASE("apply_permutation moves every field and drops marked particles") {
  ParticleStore store("particles1d", make_registry());
  store.append(257);
  const FieldId y = store.registry().require("y"), m = store.registry().require("m");
  for (std::size_t k = 0; k < store.size(); ++k) {
    store.data(y)[k] = 0.5 * k;
    store.data(m)[k] = 2.0 * k;
  }
  store.mark_for_removal(10);
  std::vector<ParticleIndex> order;
  for (ParticleIndex k = 0; k < 257; ++k)
    if (k != 10) order.push_back(k);
  std::mt19937 rng(1);
  std::shuffle(order.begin(), order.end(), rng);
  const auto generation = store.order_generation();
  store.apply_permutation(order);
  CHECK(store.order_generation() == generation + 1);
  CHECK(store.size() == 256);
  CHECK(store.marked_count() == 0);
  for (std::size_t k = 0; k < store.size(); ++k) {
    const ParticleId id = store.ids()[k];
    CHECK(id == order[k]);
    CHECK(store.data(y)[k] == 0.5 * id);
    CHECK(store.data(m)[k] == 2.0 * id);
    CHECK(store.index_of(id).value() == k);
  }
  std::vector<ParticleIndex> wrong_length(3);
  CHECK_THROWS_AS(store.apply_permutation(wrong_length), std::logic_error);
}

TEST_CASE("append_copies duplicates every field with fresh ids") {
  ParticleStore store("particles2d", make_registry());
  store.append(3);
  const FieldId x = store.registry().require("x"), zb = store.registry().require("zb");
  for (std::size_t k = 0; k < 3; ++k) {
    store.data(x)[k] = 10.0 + k;
    store.data(zb)[k] = -1.0 - k;
  }
  const std::vector<ParticleIndex> sources{2, 0, 2};
  const std::size_t first = store.append_copies(sources);
  CHECK(first == 3);
  CHECK(store.size() == 6);
  CHECK(store.data(x)[3] == 12.0);
  CHECK(store.data(zb)[4] == -1.0);
  CHECK(store.data(x)[5] == 12.0);
  CHECK(store.ids()[5] == 5);
  CHECK_THROWS_AS(store.append_copies(std::vector<ParticleIndex>{99}), std::out_of_range);
}

TEST_CASE("a reorder moves the carried fields and leaves scratch; padding and appends stay clean") {
  FieldRegistry r = make_registry();
  r.add({"x0", "m", "start-of-step copy (scratch)", FieldAccess::cold, 3, false, false});
  r.add({"s", "1", "carried, hot", FieldAccess::hot, 5});
  ParticleStore store("particles2d", std::move(r));
  const FieldId x = store.registry().require("x"), zb = store.registry().require("zb");
  const FieldId x0 = store.registry().require("x0"), s = store.registry().require("s");
  store.append(100);
  for (std::size_t k = 0; k < store.size(); ++k) {
    store.data(x)[k] = static_cast<real>(k);
    store.data(zb)[k] = -static_cast<real>(k);
    store.data(s)[k] = 10.0 * static_cast<real>(k);
    store.data(x0)[k] = 7;
  }
  for (std::size_t k = 0; k < store.size(); k += 4) store.mark_for_removal(k);  // 25 go
  std::vector<ParticleIndex> order;
  for (ParticleIndex k = 0; k < 100; ++k)
    if (k % 4 != 0) order.push_back(k);
  std::reverse(order.begin(), order.end());
  store.apply_permutation(order);
  REQUIRE(store.size() == 75);
  for (std::size_t k = 0; k < store.size(); ++k) {
    CHECK(store.data(x)[k] == static_cast<real>(order[k]));
    CHECK(store.data(zb)[k] == -static_cast<real>(order[k]));
    CHECK(store.data(s)[k] == 10.0 * static_cast<real>(order[k]));
#ifdef SPHSWE_DEBUG_CHECKS
    CHECK(std::isnan(store.data(x0)[k]));  // stale scratch shows
#endif
  }
  for (std::size_t k = store.size(); k < store.padded_size(); ++k) {  // every field's padding lanes
    CHECK(store.data(x)[k] == 1e30);
    CHECK(store.data(zb)[k] == -7);
    CHECK(store.data(x0)[k] == 3);
    CHECK(store.data(s)[k] == 5);
  }
  // Particles appended after a reorder start at the padding value in every field, scratch too,
  // and so do the lanes behind them (within the capacity: a growth would pad everything).
  const std::size_t capacity = store.capacity();
  const std::size_t first = store.append(20);
  REQUIRE(store.capacity() == capacity);
  for (std::size_t k = first; k < store.padded_size(); ++k) {
    CHECK(store.data(x)[k] == 1e30);
    CHECK(store.data(zb)[k] == -7);
    CHECK(store.data(x0)[k] == 3);
    CHECK(store.data(s)[k] == 5);
  }
  CHECK(store.data(s)[first - 1] == 10.0 * static_cast<real>(order[first - 1]));
}

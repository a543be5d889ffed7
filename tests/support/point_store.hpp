#pragma once
// A bare particle store for the neighbour-search and traversal tests: positions x, y, a
// smoothing length h and a weight m, all hot (no model behind it).
#include "sphswe/core/particle_store.hpp"

namespace sphswe::testing {

struct PointStore {
  ParticleStore store;
  FieldId x, y, h, m;
  explicit PointStore(int dim)
      : store(dim == 2 ? "particles2d" : "particles1d", [] {
          FieldRegistry r;
          r.add({"x", "m", "x", FieldAccess::hot, 1e30});
          r.add({"y", "m", "y", FieldAccess::hot, 1e30});
          r.add({"h", "m", "smoothing length", FieldAccess::hot, 1});
          r.add({"m", "m^3", "weight", FieldAccess::hot, 0});
          return r;
        }()) {
    x = store.registry().require("x");
    y = store.registry().require("y");
    h = store.registry().require("h");
    m = store.registry().require("m");
  }
};

}  // namespace sphswe::testing

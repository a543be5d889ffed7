// Stage graph: edges follow from declared field sets, independent stages may overlap,
// dependent ones never do, exceptions propagate, repeated runs reuse the graph.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "sphswe/sched/stage_graph.hpp"

using namespace sphswe;

TEST_CASE("edges come from read/write sets, transitively reduced") {
  StageGraph g;
  std::vector<std::string> order;
  auto log = [&order](std::string name) { return [&order, name] { order.push_back(name); }; };
  g.add_stage({"sort", {}, {"2d.x", "1d.s"}, log("sort")});
  g.add_stage({"rates_2d", {"2d.x"}, {"2d.rates"}, log("rates_2d")});
  g.add_stage({"rates_1d", {"1d.s"}, {"1d.rates"}, log("rates_1d")});
  g.add_stage({"couple", {"2d.x", "1d.s"}, {"interface"}, log("couple")});
  g.add_stage({"integrate_2d", {"2d.rates", "interface"}, {"2d.x"}, log("integrate_2d")});
  g.add_stage({"integrate_1d", {"1d.rates", "interface"}, {"1d.s"}, log("integrate_1d")});
  g.build();
  CHECK(g.predecessors(0).empty());
  CHECK(g.predecessors(1) == std::vector<std::size_t>{0});
  CHECK(g.predecessors(2) == std::vector<std::size_t>{0});
  CHECK(g.predecessors(3) == std::vector<std::size_t>{0});
  // integrate_2d needs rates_2d (reads its output) and couple (reads interface; couple reads
  // the x it overwrites); sort -> integrate_2d is implied and dropped.
  CHECK(g.predecessors(4) == std::vector<std::size_t>{1, 3});
  CHECK(g.predecessors(5) == std::vector<std::size_t>{2, 3});
  g.run();
  g.run();
  CHECK(g.runs() == 2);
  REQUIRE(order.size() == 12);
  auto position = [&](const std::string& name) {
    return std::find(order.begin(), order.end(), name) - order.begin();
  };
  CHECK(position("sort") < position("rates_2d"));
  CHECK(position("couple") < position("integrate_1d"));
  MESSAGE(g.describe());
}

TEST_CASE("independent stages run concurrently; a failing stage's exception reaches run()") {
  tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
  StageGraph g;
  std::atomic<int> running{0}, overlap{0};
  auto busy = [&] {
    const int now = ++running;
    if (now > 1) overlap = 1;
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
    while (std::chrono::steady_clock::now() < until && !overlap) std::this_thread::yield();
    --running;
  };
  g.add_stage({"a", {"x"}, {"a.out"}, busy});
  g.add_stage({"b", {"x"}, {"b.out"}, busy});
  g.add_stage({"fails", {"a.out", "b.out"}, {"c"}, [] { throw std::runtime_error("stage failed on purpose"); }});
  g.build();
  CHECK_THROWS_WITH_AS(g.run(), "stage failed on purpose", std::runtime_error);
  CHECK(overlap == 1);
  CHECK(g.stage_seconds(0) > 0);
}

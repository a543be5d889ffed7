#pragma once
// The per-step stage graph: a oneTBB flow graph built once per run and triggered each step.
//
// Each stage declares the fields it reads and writes (by name, e.g. "2d.d", "1d.Q"). Edges
// follow from those sets in declaration order: stage B depends on an earlier stage A when
// A writes something B reads or writes, or A reads something B writes. Stages with no such
// conflict may run concurrently (the 1D and 2D rate stages, for instance), and by
// construction no two concurrent stages write the same field. Inside a stage the body runs
// its own tbb::parallel_for over blocks of cells. Redundant edges (implied by a path) are
// dropped so the graph drawn in describe() is the one that constrains the schedule.
#include <tbb/flow_graph.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sphswe {

struct StageSpec {
  std::string name;
  std::vector<std::string> reads;
  std::vector<std::string> writes;
  std::function<void()> body;
};

class StageGraph {
 public:
  /// Adds a stage; only before build(). Returns its index.
  std::size_t add_stage(StageSpec stage);
  /// Derives the edges and creates the flow-graph nodes.
  void build();
  /// Runs every stage once, respecting the dependencies; rethrows the first exception a
  /// stage threw (after the graph has drained).
  void run();

  std::size_t stage_count() const noexcept { return stages_.size(); }
  const StageSpec& stage(std::size_t k) const { return stages_.at(k); }
  /// Direct predecessors of stage k after transitive reduction.
  const std::vector<std::size_t>& predecessors(std::size_t k) const { return predecessors_.at(k); }
  /// Accumulated wall time of stage k over all runs (s).
  double stage_seconds(std::size_t k) const { return seconds_.at(k); }
  std::size_t runs() const noexcept { return runs_; }
  /// "stage <- predecessors" lines, for the README and --verbose output.
  std::string describe() const;

 private:
  std::vector<StageSpec> stages_;
  std::vector<std::vector<std::size_t>> predecessors_;
  std::vector<double> seconds_;
  std::size_t runs_ = 0;
  bool built_ = false;
  std::exception_ptr failure_;
  std::unique_ptr<tbb::flow::graph> graph_;
  std::unique_ptr<tbb::flow::broadcast_node<tbb::flow::continue_msg>> start_;
  std::vector<std::unique_ptr<tbb::flow::continue_node<tbb::flow::continue_msg>>> nodes_;
};

}  // namespace sphswe

#include "sphswe/sched/stage_graph.hpp"

#include <algorithm>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace sphswe {
namespace {

bool intersects(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  for (const auto& x : a)
    if (std::find(b.begin(), b.end(), x) != b.end()) return true;
  return false;
}

}  // namespace

std::size_t StageGraph::add_stage(StageSpec stage) {
  if (built_) throw std::logic_error("stage graph: add_stage after build");
  if (!stage.body) throw std::logic_error("stage graph: stage '" + stage.name + "' has no body");
  stages_.push_back(std::move(stage));
  return stages_.size() - 1;
}

void StageGraph::build() {
  if (built_) throw std::logic_error("stage graph: built twice");
  const std::size_t n = stages_.size();
  // Full dependency relation from the declared field sets.
  std::vector<std::vector<bool>> depends(n, std::vector<bool>(n, false));
  for (std::size_t b = 0; b < n; ++b)
    for (std::size_t a = 0; a < b; ++a) {
      const StageSpec& A = stages_[a];
      const StageSpec& B = stages_[b];
      depends[b][a] = intersects(A.writes, B.reads) || intersects(A.writes, B.writes) || intersects(A.reads, B.writes);
    }
  // reach[b][a]: a path a -> ... -> b exists. Stages are in topological order already.
  std::vector<std::vector<bool>> reach(n, std::vector<bool>(n, false));
  for (std::size_t b = 0; b < n; ++b)
    for (std::size_t a = 0; a < b; ++a)
      if (depends[b][a]) {
        reach[b][a] = true;
        for (std::size_t z = 0; z < a; ++z)
          if (reach[a][z]) reach[b][z] = true;
      }
  // Transitive reduction: keep a -> b unless some c between them has a -> c -> b.
  predecessors_.assign(n, {});
  for (std::size_t b = 0; b < n; ++b)
    for (std::size_t a = 0; a < b; ++a) {
      if (!depends[b][a]) continue;
      bool implied = false;
      for (std::size_t c = a + 1; c < b && !implied; ++c) implied = reach[b][c] && reach[c][a];
      if (!implied) predecessors_[b].push_back(a);
    }

  graph_ = std::make_unique<tbb::flow::graph>();
  start_ = std::make_unique<tbb::flow::broadcast_node<tbb::flow::continue_msg>>(*graph_);
  seconds_.assign(n, 0.0);
  nodes_.clear();
  for (std::size_t k = 0; k < n; ++k) {
    nodes_.push_back(std::make_unique<tbb::flow::continue_node<tbb::flow::continue_msg>>(
        *graph_, [this, k](const tbb::flow::continue_msg&) {
          if (failure_) return tbb::flow::continue_msg{};  // a stage failed: drain without work
          const auto t0 = std::chrono::steady_clock::now();
          try {
            stages_[k].body();
          } catch (...) {
            static std::mutex failure_mutex;
            std::lock_guard lock(failure_mutex);
            if (!failure_) failure_ = std::current_exception();
          }
          seconds_[k] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          return tbb::flow::continue_msg{};
        }));
  }
  for (std::size_t b = 0; b < n; ++b) {
    if (predecessors_[b].empty()) tbb::flow::make_edge(*start_, *nodes_[b]);
    for (std::size_t a : predecessors_[b]) tbb::flow::make_edge(*nodes_[a], *nodes_[b]);
  }
  built_ = true;
}

void StageGraph::run() {
  if (!built_) throw std::logic_error("stage graph: run before build");
  failure_ = nullptr;
  start_->try_put(tbb::flow::continue_msg{});
  graph_->wait_for_all();
  ++runs_;
  if (failure_) std::rethrow_exception(std::exchange(failure_, nullptr));
}

std::string StageGraph::describe() const {
  std::ostringstream out;
  for (std::size_t k = 0; k < stages_.size(); ++k) {
    out << stages_[k].name << " <- ";
    if (predecessors_.empty() || predecessors_[k].empty()) out << "(step start)";
    for (std::size_t p = 0; p < (predecessors_.empty() ? 0 : predecessors_[k].size()); ++p)
      out << (p ? ", " : "") << stages_[predecessors_[k][p]].name;
    out << '\n';
  }
  return out.str();
}

}  // namespace sphswe

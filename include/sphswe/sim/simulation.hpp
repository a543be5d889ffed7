#pragma once
// The run driver: builds the models from a case, builds the step's stage graph once, and
// marches in time, writing frames, probes, the volume ledger, progress and summary.json.
//
// Failure handling: bad input is found while constructing (InputError, before any output
// exists). A numerical failure during the run stops it, writes the ledger and probes so far,
// a summary.json with status "numerical_failure", and rethrows (exit code 3).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sphswe/couple/coupler.hpp"
#include "sphswe/io/case_file.hpp"
#include "sphswe/sched/stage_graph.hpp"
#include "sphswe/sim/model.hpp"
#include "sphswe/sim/volume_ledger.hpp"

namespace sphswe::swe1d {
class ReachModel;
}
namespace sphswe::swe2d {
class RegionModel;
}

namespace sphswe::sim {

struct RunOptions {
  std::filesystem::path out_dir;  ///< empty: out/<case name>
  int threads = 0;                ///< 0: all cores
  bool quiet = false;
};

struct RunSummary {
  std::string status;  ///< "completed" or "numerical_failure"
  std::int64_t steps = 0;
  real simulated_time = 0, wall_seconds = 0;
  real worst_relative_closure = 0;
  std::size_t particles_1d = 0, particles_2d = 0;
};

class Simulation {
 public:
  /// Builds every model from the case (InputError for inconsistent input).
  explicit Simulation(const io::CaseFile& case_file);
  ~Simulation();

  /// Runs to time.end. Throws NumericalFailure (after writing what it has) on failure.
  RunSummary run(const RunOptions& options);

  const std::string& case_name() const noexcept { return case_name_; }
  const std::vector<std::unique_ptr<Model>>& models() const noexcept { return models_; }
  /// One line per model: particle counts etc., for `sphswe check`.
  std::string describe() const;
  /// The stage graph of a step, as "stage <- predecessors" lines.
  std::string describe_stage_graph();
  /// Wall time spent in each stage of the step graph over the last run (s), by stage name.
  std::vector<std::pair<std::string, double>> stage_seconds() const;

 private:
  struct Probes;
  void build_graph();
  /// The coupler of the case's [[interface]] tables (none without), between its two models.
  void build_coupler(const io::Params& root, swe1d::ReachModel* reaches, swe2d::RegionModel* regions);

  /// A gauge or profile resolved from the case: where it samples.
  struct GaugeSite {
    std::string name;
    const Model* model;  ///< the model that samples it (1D reaches or 2D regions)
    ProbePoint point;
  };
  struct ProfileLine {
    std::string name;
    const Model* model;
    std::vector<ProbePoint> points;
    std::vector<real> times;  ///< sorted
  };

  io::CaseFile case_file_;
  std::vector<GaugeSite> gauge_sites_;
  std::vector<ProfileLine> profile_lines_;
  std::string case_name_;
  std::vector<std::unique_ptr<Model>> models_;
  std::unique_ptr<couple::Coupler> coupler_;  ///< none without [[interface]]
  StepContext context_;
  StageGraph graph_;
  bool graph_built_ = false;
};

}  // namespace sphswe::sim

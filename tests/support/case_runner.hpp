#pragma once
// Runs a case from cases/ in-process (quiet, into a fresh temporary folder) and keeps the
// Simulation, so a test can sample the final state and read the outputs. The folder goes with
// the run (support/temp_dir.hpp; a ctest pass wrote 140 MB of them into /tmp and left them
// there).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sphswe/io/case_file.hpp"
#include "sphswe/sim/case_schema.hpp"
#include "sphswe/sim/simulation.hpp"
#include "support/temp_dir.hpp"

namespace sphswe::testing {

struct CaseRun {
  std::unique_ptr<TempDir> folder;  ///< out_dir; first, so it goes after the simulation
  std::unique_ptr<sim::Simulation> simulation;
  sim::RunSummary summary;
  std::filesystem::path out_dir;
  const sim::Model& model(std::size_t k = 0) const { return *simulation->models().at(k); }
};

inline std::filesystem::path case_path(const std::string& name, const std::string& file = "case.toml") {
  return std::filesystem::path(SPHSWE_CASES_DIR) / name / file;
}

/// Runs cases/<name>/<file> (a case folder may hold variants besides case.toml).
inline CaseRun run_case(const std::string& name, const std::vector<std::string>& overrides = {},
                        const std::string& file = "case.toml") {
  CaseRun run;
  run.folder = std::make_unique<TempDir>("sphswe_test_" + name);
  run.out_dir = run.folder->path;
  const io::CaseFile loaded = io::load_case(case_path(name, file), sim::case_schema(), overrides);
  run.simulation = std::make_unique<sim::Simulation>(loaded);
  sim::RunOptions options;
  options.out_dir = run.out_dir;
  options.quiet = true;
  run.summary = run.simulation->run(options);
  return run;
}

}  // namespace sphswe::testing

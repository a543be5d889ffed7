#pragma once
// Runs a case from cases/ in-process (quiet, into a fresh temporary folder) and keeps the
// Simulation, so a test can sample the final state and read the outputs. The folder goes with
// the run (a ctest pass wrote 140 MB of them into /tmp and left them there); set
// SPHSWE_KEEP_TEST_OUTPUT=1 to keep them for a look.
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "sphswe/io/case_file.hpp"
#include "sphswe/sim/case_schema.hpp"
#include "sphswe/sim/simulation.hpp"

namespace sphswe::testing {

/// Owns a run's output folder: removes it, with everything in it, when the run goes (or when
/// the run throws before it is handed back).
class OutputFolder {
 public:
  OutputFolder() = default;
  explicit OutputFolder(std::filesystem::path path) : path_(std::move(path)) {}
  OutputFolder(OutputFolder&& other) noexcept : path_(std::exchange(other.path_, {})) {}
  OutputFolder& operator=(OutputFolder&& other) noexcept {
    if (this != &other) {
      remove();
      path_ = std::exchange(other.path_, {});
    }
    return *this;
  }
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  ~OutputFolder() { remove(); }
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  void remove() noexcept {
    const char* keep = std::getenv("SPHSWE_KEEP_TEST_OUTPUT");
    if (path_.empty() || (keep && *keep && std::string(keep) != "0")) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::filesystem::path path_;
};

struct CaseRun {
  std::unique_ptr<sim::Simulation> simulation;
  sim::RunSummary summary;
  std::filesystem::path out_dir;
  OutputFolder folder;  ///< removes out_dir when the run goes
  const sim::Model& model(std::size_t k = 0) const { return *simulation->models().at(k); }
};

inline std::filesystem::path case_path(const std::string& name, const std::string& file = "case.toml") {
  return std::filesystem::path(SPHSWE_CASES_DIR) / name / file;
}

/// Runs cases/<name>/<file> (a case folder may hold variants besides case.toml).
inline CaseRun run_case(const std::string& name, const std::vector<std::string>& overrides = {},
                        const std::string& file = "case.toml") {
  static std::atomic<int> counter{0};
  CaseRun run;
  run.out_dir = std::filesystem::temp_directory_path() /
                ("sphswe_test_" + name + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(run.out_dir);
  run.folder = OutputFolder(run.out_dir);
  const io::CaseFile loaded = io::load_case(case_path(name, file), sim::case_schema(), overrides);
  run.simulation = std::make_unique<sim::Simulation>(loaded);
  sim::RunOptions options;
  options.out_dir = run.out_dir;
  options.quiet = true;
  run.summary = run.simulation->run(options);
  return run;
}

}  // namespace sphswe::testing

// sphswe: the command-line interface (README, "Running cases").
//   sphswe run CASE.toml [--out DIR] [--set key=value]... [--threads N] [--quiet]
//   sphswe check CASE.toml [--set key=value]...
//   sphswe schema            (the case-file key reference, Markdown)
// Exit codes: 0 success, 2 bad input, 3 numerical failure, 1 anything else.
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sphswe/core/error.hpp"
#include "sphswe/io/case_file.hpp"
#include "sphswe/sim/case_schema.hpp"
#include "sphswe/sim/simulation.hpp"
#include "sphswe/simd/batch.hpp"

namespace {

constexpr int exit_ok = 0, exit_other = 1, exit_bad_input = 2, exit_numerical = 3;

const char* const general_help =
    "sphswe " SPHSWE_VERSION " - SPH shallow-water engine (1D reaches, 2D regions, coupled)\n"
    "\n"
    "usage:\n"
    "  sphswe run CASE.toml [--out DIR] [--set key=value]... [--threads N] [--quiet]\n"
    "  sphswe check CASE.toml [--set key=value]...\n"
    "  sphswe schema\n"
    "  sphswe COMMAND --help\n"
    "\n"
    "exit codes: 0 success, 2 bad input, 3 numerical failure, 1 anything else\n";

const char* const run_help =
    "usage: sphswe run CASE.toml [--out DIR] [--set key=value]... [--threads N] [--quiet]\n"
    "\n"
    "Runs a case. Writes into DIR (default out/<case.name>/): result.h5, result.xdmf,\n"
    "probes/*.csv, ledger.csv, summary.json. Progress goes to stderr.\n"
    "\n"
    "  --out DIR        output folder\n"
    "  --set key=value  override a case key, e.g. --set time.end=5 --set reach[0].spacing=0.5\n"
    "  --threads N      use at most N worker threads (default: all cores)\n"
    "  --quiet          no progress output\n";

const char* const check_help =
    "usage: sphswe check CASE.toml [--set key=value]...\n"
    "\n"
    "Validates a case without running it: prints every resolved parameter with its units and\n"
    "where its value comes from (file line, default or --set), and the particles it makes.\n";

const char* const schema_help =
    "usage: sphswe schema\n"
    "\n"
    "Prints the reference of every case-file key (type, units, default, range, meaning) as Markdown.\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Arguments {
  std::string command;
  std::string case_file;
  std::string out_dir;
  std::vector<std::string> overrides;
  int threads = 0;
  bool quiet = false;
  bool help = false;
};

Arguments parse(int argc, char** argv) {
  Arguments a;
  std::vector<std::string_view> args(argv + 1, argv + argc);
  if (args.empty()) throw UsageError("no command given");
  std::size_t k = 0;
  if (args[0] == "--help" || args[0] == "-h") {
    a.help = true;
    return a;
  }
  if (args[0] == "--version") {
    a.command = "version";
    return a;
  }
  a.command = std::string(args[k++]);
  if (a.command != "run" && a.command != "check" && a.command != "schema")
    throw UsageError("unknown command '" + a.command + "'");
  auto value_of = [&](std::string_view flag) -> std::string {
    if (k + 1 >= args.size()) throw UsageError(std::string(flag) + " needs a value");
    return std::string(args[++k]);
  };
  for (; k < args.size(); ++k) {
    const std::string_view arg = args[k];
    if (arg == "--help" || arg == "-h") a.help = true;
    else if (arg == "--out" && a.command == "run") a.out_dir = value_of(arg);
    else if (arg == "--set" && a.command != "schema") a.overrides.push_back(value_of(arg));
    else if (arg.starts_with("--set=") && a.command != "schema") a.overrides.emplace_back(arg.substr(6));
    else if (arg == "--threads" && a.command == "run") {
      const std::string v = value_of(arg);
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0' || n < 1 || n > 4096)
        throw UsageError("--threads needs a positive whole number, got '" + v + "'");
      a.threads = static_cast<int>(n);
    } else if (arg == "--quiet" && a.command == "run") a.quiet = true;
    else if (arg.starts_with("-")) throw UsageError("unknown option '" + std::string(arg) + "' for '" + a.command + "'");
    else if (a.case_file.empty() && a.command != "schema") a.case_file = std::string(arg);
    else throw UsageError("unexpected argument '" + std::string(arg) + "'");
  }
  if (!a.help && a.command != "schema" && a.case_file.empty()) throw UsageError("'" + a.command + "' needs a CASE.toml");
  return a;
}

int run_command(const Arguments& a) {
  if (a.command == "version") {
    std::printf("sphswe %s (xsimd %s)\n", SPHSWE_VERSION, sphswe::simd_arch_name());
    return exit_ok;
  }
  if (a.command == "schema") {
    std::cout << sphswe::io::schema_reference_markdown(sphswe::sim::case_schema());
    return exit_ok;
  }
  std::optional<tbb::global_control> thread_limit;
  if (a.threads > 0) thread_limit.emplace(tbb::global_control::max_allowed_parallelism, a.threads);

  const sphswe::io::CaseFile case_file = sphswe::io::load_case(a.case_file, sphswe::sim::case_schema(), a.overrides);
  sphswe::sim::Simulation simulation(case_file);
  if (a.command == "check") {
    std::cout << "# " << case_file.file.string() << ": valid\n" << case_file.resolved_listing() << "\n# particles\n"
              << simulation.describe() << "\n# stage graph of one step\n" << simulation.describe_stage_graph();
    return exit_ok;
  }
  sphswe::sim::RunOptions options;
  options.out_dir = a.out_dir;
  options.threads = a.threads;
  options.quiet = a.quiet;
  const sphswe::sim::RunSummary summary = simulation.run(options);
  if (!a.quiet)
    std::fprintf(stderr, "%s: %lld steps, %.6g s simulated in %.3g s wall, volume error %.2e, output in %s\n",
                 simulation.case_name().c_str(), static_cast<long long>(summary.steps), summary.simulated_time,
                 summary.wall_seconds, summary.worst_relative_closure,
                 (a.out_dir.empty() ? "out/" + simulation.case_name() : a.out_dir).c_str());
  return exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
  Arguments arguments;
  try {
    arguments = parse(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sphswe: %s\n\n%s", e.what(), general_help);
    return exit_bad_input;
  }
  if (arguments.help) {
    const char* text = arguments.command == "run"     ? run_help
                       : arguments.command == "check" ? check_help
                       : arguments.command == "schema" ? schema_help
                                                       : general_help;
    std::fputs(text, stdout);
    return exit_ok;
  }
  try {
    return run_command(arguments);
  } catch (const sphswe::InputError& e) {
    std::fprintf(stderr, "sphswe: bad input: %s\n", e.what());
    return exit_bad_input;
  } catch (const sphswe::NumericalFailure& e) {
    std::fprintf(stderr, "sphswe: %s\n(output so far kept; summary.json has status \"numerical_failure\")\n", e.what());
    return exit_numerical;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphswe: error: %s\n", e.what());
    return exit_other;
  }
}

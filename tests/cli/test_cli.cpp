// End-to-end tests of the command-line interface: the real `sphswe` binary is run on small
// case files written into a fresh temporary folder per test, and its exit code, messages and
// output files are checked (README, "Running cases"; engine/app/main.cpp).
#include <doctest/doctest.h>

#include "support/shell.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

constexpr int exit_ok = 0, exit_bad_input = 2, exit_numerical = 3;

// A tiny wet dam break, structured like cases/dambreak_wet_1d/case.toml: a 100 m reach at
// 2 m spacing run for 0.5 s (a few steps, well under a second).
const std::string base_case = R"(# Tiny wet dam break for the CLI tests.
[case]
name = "tiny_dambreak"
description = "1D wet dam break 10 m | 1 m in a 100 m channel"

[time]
end = 0.5
output_interval = 0.25

[[reach]]
name = "channel"
centreline = [[0.0, 0.0], [100.0, 0.0]]
spacing = 2.0
layout = "equal_mass"

[[reach.station]]
s = 0.0
shape = "rectangular"
bottom_width = 1.0

[[reach.initial]]
from = 0.0
to = 50.0
depth = 10.0

[[reach.initial]]
from = 50.0
to = 100.0
depth = 1.0

[[gauge]]
name = "dam"
reach = "channel"
s = 50.0

[[profile]]
name = "centreline"
reach = "channel"
samples = 51
times = [0.5]
)";

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  REQUIRE_MESSAGE(out.good(), "cannot write " << file.string());
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// `text` with the first `from` replaced by `to`; `from` must occur.
std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, "the base case has no '" << from << "'");
  return text.substr(0, at) + to + text.substr(at + from.size());
}

// 1-based line of the first line of `text` that is exactly `line`.
unsigned line_number(const std::string& text, const std::string& line) {
  std::istringstream rows(text);
  std::string row;
  for (unsigned n = 1; std::getline(rows, row); ++n)
    if (row == line) return n;
  FAIL("no line '" << line << "' in the case text");
  return 0;
}

using sphswe::testing::shell_quote;

struct Result {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// A fresh, empty folder under the system temp folder, removed afterwards.
class Sandbox {
 public:
  Sandbox() {
    static std::atomic<unsigned> counter{0};
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    dir_ = fs::temp_directory_path() /
           ("sphswe_test_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" +
            std::to_string(stamp));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~Sandbox() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Sandbox(const Sandbox&) = delete;
  Sandbox& operator=(const Sandbox&) = delete;

  const fs::path& dir() const { return dir_; }
  fs::path path(const std::string& name) const { return dir_ / name; }

  fs::path write_case(const std::string& text, const std::string& name = "case.toml") const {
    const fs::path file = path(name);
    write_text(file, text);
    return file;
  }

  // Runs `sphswe ARGS...` in the sandbox folder (so a default out/ lands here too), with stdout
  // and stderr captured to files and stdin from /dev/null.
  Result run(const std::vector<std::string>& args) const {
    const fs::path out_file = path(".stdout"), err_file = path(".stderr");
    std::string command = "cd ";
    command.append(shell_quote(dir_.string())).append(" && ").append(shell_quote(SPHSWE_CLI_PATH));
    for (const auto& arg : args) command.append(" ").append(shell_quote(arg));
    command.append(" </dev/null >").append(shell_quote(out_file.string()));
    command.append(" 2>").append(shell_quote(err_file.string()));
    const int status = std::system(command.c_str());
    Result result;
    result.exit_code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = read_text(out_file);
    result.err = read_text(err_file);
    fs::remove(out_file);
    fs::remove(err_file);
    return result;
  }

 private:
  fs::path dir_;
};

void show(const std::string& what, const Result& r) {
  MESSAGE(what << ": exit " << r.exit_code << "\n--- stderr:\n" << r.err << "--- stdout (first 600 chars):\n"
               << r.out.substr(0, 600));
}

// The number after `"key": ` in summary.json, or NaN.
double json_number(const std::string& json, const std::string& key) {
  const std::regex pattern("\"" + key + "\"\\s*:\\s*(-?[0-9.eE+-]+)");
  std::smatch match;
  if (!std::regex_search(json, match, pattern)) return std::nan("");
  return std::stod(match[1].str());
}

std::string json_string(const std::string& json, const std::string& key) {
  const std::regex pattern("\"" + key + "\"\\s*:\\s*\"([^\"]*)\"");
  std::smatch match;
  if (!std::regex_search(json, match, pattern)) return "<no \"" + key + "\">";
  return match[1].str();
}

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

// A probe CSV header: comma-separated "name [units]" columns, the first one given.
void check_csv_header(const fs::path& file, const std::string& first_column) {
  const std::string header = first_line(read_text(file));
  INFO("header of " << file.filename().string() << ": " << header);
  CHECK(header.starts_with(first_column + ","));
  std::istringstream columns(header);
  std::string column;
  int count = 0;
  const std::regex named_with_units(R"([A-Za-z_][A-Za-z0-9_ ]* \[[^\]]+\])");
  while (std::getline(columns, column, ',')) {
    ++count;
    CHECK_MESSAGE(std::regex_match(column, named_with_units), "column '" << column << "' is not 'name [units]'");
  }
  CHECK(count >= 3);
}

fs::path find_probe(const fs::path& probes, const std::string& prefix) {
  if (!fs::is_directory(probes)) return {};
  for (const auto& entry : fs::directory_iterator(probes)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(prefix) && name.ends_with(".csv")) return entry.path();
  }
  return {};
}

void require_cli() {
  REQUIRE_MESSAGE(fs::exists(SPHSWE_CLI_PATH),
                  "the sphswe binary " SPHSWE_CLI_PATH " is not built; build the 'sphswe' target first");
}

}  // namespace

TEST_SUITE("cli") {

TEST_CASE("check on a valid case lists every resolved key with its units and origin") {
  require_cli();
  Sandbox box;
  const fs::path file = box.write_case(base_case);
  const Result r = box.run({"check", file.string(), "--set", "time.cfl=0.5"});
  show("check", r);
  REQUIRE(r.exit_code == exit_ok);
  CHECK(contains(r.out, "valid"));
  // A key from the file: value, units, line.
  const std::regex end_row(R"(time\.end = 0\.5 +\[s\] +\(file line )" + std::to_string(line_number(base_case, "end = 0.5")) +
                           R"(\))");
  CHECK(std::regex_search(r.out, end_row));
  // A default and a --set value.
  CHECK(std::regex_search(r.out, std::regex(R"(time\.min_dt = \S+ +\[s\] +\(default\))")));
  CHECK(std::regex_search(r.out, std::regex(R"(time\.cfl = 0\.5 +\[1\] +\(--set\))")));
  CHECK(std::regex_search(r.out, std::regex(R"(reach\[0\]\.spacing = 2\.0 +\[m\] +\(file line \d+\))")));
  CHECK(contains(r.out, "particles"));
  CHECK(r.err.empty());
  CHECK_FALSE(fs::exists(box.path("out")));  // check writes nothing
}

// The coupler is a node between each rates evaluation's derive and rates phases, twice a step
// (couple/coupler.hpp): both models' rates read the interface buffers it has just set.
TEST_CASE("check on a coupled case shows the coupler between derive and rates, after predict and after correct") {
  require_cli();
  Sandbox box;
  const fs::path file = box.write_case(
      "[case]\nname = \"joined\"\n[time]\nend = 0.5\n[[region]]\nname = \"basin\"\n"
      "outline = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]\nspacing = 0.5\n"
      "[[region.initial]]\ndepth = 1.0\n"
      "[[reach]]\nname = \"r\"\ncentreline = [[-10.0, 5.0], [0.0, 5.0]]\nspacing = 0.5\n"
      "[[reach.station]]\nshape = \"rectangular\"\nbottom_width = 10.0\n[[reach.initial]]\ndepth = 1.0\n"
      "[[interface]]\nname = \"i\"\nreach = \"r\"\nend = \"downstream\"\nregion = \"basin\"\nedge = 3\n");
  const Result r = box.run({"check", file.string()});
  show("check", r);
  REQUIRE(r.exit_code == exit_ok);
  for (const char* edge : {"couple_mid <- 1d.derive_mid, 2d.derive_mid", "1d.rates_mid <- couple_mid",
                           "2d.rates_mid <- couple_mid", "couple_end <- 1d.derive_end, 2d.derive_end",
                           "1d.rates_end <- couple_end", "2d.rates_end <- couple_end"})
    CHECK_MESSAGE(contains(r.out, edge), "the stage graph has no edge '" << edge << "'");
}

TEST_CASE("run --quiet on a valid case writes every output and nothing to stderr") {
  require_cli();
  Sandbox box;
  const fs::path file = box.write_case(base_case);
  const fs::path out = box.path("result");
  const Result r = box.run({"run", file.string(), "--quiet", "--out", out.string()});
  show("run --quiet", r);
  REQUIRE(r.exit_code == exit_ok);
  CHECK_MESSAGE(r.err.empty(), "--quiet printed to stderr: " << r.err);
  for (const char* name : {"result.h5", "result.xdmf", "ledger.csv", "summary.json"})
    CHECK_MESSAGE(fs::is_regular_file(out / name), "missing " << name);
  const std::string summary = read_text(out / "summary.json");
  MESSAGE("summary.json:\n" << summary);
  CHECK(json_string(summary, "status") == "completed");
  CHECK(json_number(summary, "simulated_time_s") == doctest::Approx(0.5));

  const fs::path gauge = out / "probes" / "gauge_dam.csv";
  REQUIRE_MESSAGE(fs::is_regular_file(gauge), "missing probes/gauge_dam.csv");
  check_csv_header(gauge, "time [s]");
  const fs::path profile = find_probe(out / "probes", "profile_centreline");
  REQUIRE_MESSAGE(!profile.empty(), "no probes/profile_centreline*.csv");
  check_csv_header(profile, "s [m]");
  CHECK(first_line(read_text(out / "ledger.csv")).starts_with("time [s],"));
}

TEST_CASE("run without --quiet reports progress on stderr when it is not a terminal") {
  require_cli();
  Sandbox box;
  const fs::path file = box.write_case(base_case);
  const Result r = box.run({"run", file.string(), "--out", box.path("result").string()});
  show("run", r);
  REQUIRE(r.exit_code == exit_ok);
  REQUIRE_FALSE(r.err.empty());
  // Plain lines (no carriage-return bar) when stderr is a file.
  CHECK_FALSE(contains(r.err, "\r"));
  CHECK((contains(r.err, "progress:") || contains(r.err, "finished:")));
  CHECK(contains(r.err, "steps"));
  CHECK(contains(r.err, "tiny_dambreak"));
}

TEST_CASE("bad input exits 2 with a message naming file, line and key, and writes no output") {
  require_cli();
  Sandbox box;
  struct Variant {
    std::string text;                    // the case file ("" with no_file: not written)
    std::vector<std::string> extra;      // more arguments (--set ...)
    std::vector<std::string> expected;   // parts the message must contain
    bool no_file = false;
  };
  const std::string label = box.path("case.toml").string();  // how messages name the file
  const auto at_line = [&](const std::string& text, const std::string& line) {
    return label + ":" + std::to_string(line_number(text, line)) + ":";
  };
  Variant v;

  SUBCASE("unknown key (a typo in [time])") {
    v.text = replaced(base_case, "end = 0.5\n", "end = 0.5\nned = 1\n");
    v.expected = {at_line(v.text, "ned = 1"), "unknown key", "'time.ned'", "did you mean 'end'"};
  }
  SUBCASE("wrong type") {
    v.text = replaced(base_case, "end = 0.5\n", "end = \"abc\"\n");
    v.expected = {at_line(v.text, "end = \"abc\""), "'time.end'", "real number"};
  }
  SUBCASE("missing required key") {
    v.text = replaced(base_case, "end = 0.5\n", "");
    v.expected = {at_line(v.text, "[time]"), "missing required key", "'time.end'"};
  }
  SUBCASE("malformed TOML: unclosed table header") {
    v.text = replaced(base_case, "[time]\n", "[time\n");
    v.expected = {at_line(v.text, "[time"), "invalid TOML"};
  }
  SUBCASE("malformed TOML: unclosed array") {
    v.text = replaced(base_case, "[100.0, 0.0]]\n", "[100.0, 0.0]\n");
    // toml11 notices the missing ']' on the line after the array.
    v.expected = {at_line(v.text, "spacing = 2.0"), "invalid TOML", "centreline"};
  }
  SUBCASE("missing case file") {
    v.no_file = true;
    v.expected = {label, "cannot be opened", "no such file"};
  }
  SUBCASE("--set with an unknown key") {
    v.text = base_case;
    v.extra = {"--set", "time.ned=1"};
    v.expected = {"--set time.ned=1", "unknown key", "'time.ned'"};
  }
  SUBCASE("--set with a bad value") {
    v.text = base_case;
    v.extra = {"--set", "time.end=abc"};
    v.expected = {"--set time.end=abc", "'time.end'", "real number", "abc"};
  }
  SUBCASE("--set with an out-of-range value") {
    v.text = base_case;
    v.extra = {"--set", "time.end=-1"};
    v.expected = {"--set time.end=-1", "'time.end'", "> 0"};
  }
  SUBCASE("out-of-range value") {
    v.text = replaced(base_case, "end = 0.5\n", "end = 0.5\ncfl = 2\n");
    v.expected = {at_line(v.text, "cfl = 2"), "'time.cfl'", "<= 1", "got 2"};
  }
  SUBCASE("wrong choice") {
    v.text = replaced(base_case, "layout = \"equal_mass\"", "layout = \"foo\"");
    v.expected = {at_line(v.text, "layout = \"foo\""), "'reach[0].layout'", "'equal_mass'", "'uniform'", "foo"};
  }
  SUBCASE("surveyed station with points not increasing across") {
    v.text = replaced(base_case, "shape = \"rectangular\"\n",
                      "shape = \"surveyed\"\npoints = [[0.0, 2.0], [1.0, 0.0], [0.5, 0.0], [2.0, 2.0]]\n");
    v.expected = {at_line(v.text, "points = [[0.0, 2.0], [1.0, 0.0], [0.5, 0.0], [2.0, 2.0]]"),
                  "'reach[0].station[0].points'"};
  }
  SUBCASE("surveyed station with a point that is not a pair") {
    v.text = replaced(base_case, "shape = \"rectangular\"\n",
                      "shape = \"surveyed\"\npoints = [[0.0, 2.0], [1.0], [2.0, 2.0]]\n");
    v.expected = {at_line(v.text, "points = [[0.0, 2.0], [1.0], [2.0, 2.0]]"), "'reach[0].station[0].points[1]'",
                  "pair"};
  }

  // Open boundaries: each kind's data are checked, and data a kind does not use are errors.
  const auto with_boundary = [&](const std::string& table) {
    return replaced(base_case, "[[gauge]]\n", "[[reach.boundary]]\nname = \"in\"\nend = \"upstream\"\n" + table + "[[gauge]]\n");
  };
  SUBCASE("open boundary: a discharge inflow without its discharge") {
    v.text = with_boundary("kind = \"discharge\"\n");
    v.expected = {at_line(v.text, "[[reach.boundary]]"), "'reach[0].boundary[0]'", "'discharge' or 'hydrograph'"};
  }
  SUBCASE("open boundary: a key its kind does not use") {
    v.text = with_boundary("kind = \"discharge\"\ndischarge = 1.0\ndepth = 2.0\n");
    v.expected = {at_line(v.text, "depth = 2.0"), "'reach[0].boundary[0].depth'", "does not apply to kind 'discharge'"};
  }
  SUBCASE("open boundary: a hydrograph whose times do not increase") {
    v.text = with_boundary("kind = \"discharge\"\nhydrograph = [[0.0, 1.0], [10.0, 2.0], [5.0, 1.0]]\n");
    v.expected = {at_line(v.text, "hydrograph = [[0.0, 1.0], [10.0, 2.0], [5.0, 1.0]]"), "'reach[0].boundary[0].hydrograph'",
                  "increasing"};
  }
  SUBCASE("open boundary: normal depth on a flat bed without a slope") {
    v.text = with_boundary("kind = \"normal_depth\"\n");
    v.expected = {"'reach[0].boundary[0]", "positive slope"};
  }

  // 2D regions: geometry that cannot be built is bad input too, named by key and line.
  const std::string region_case =
      "[case]\nname = \"basin\"\n[time]\nend = 0.5\n[[region]]\nname = \"basin\"\n"
      "outline = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]\nspacing = 0.5\n"
      "[[region.initial]]\ndepth = 1.0\n";
  SUBCASE("2D: an arc whose end points are not on one circle around its centre") {
    v.text = region_case + "[[region.arc]]\nedge = 1\ncentre = [3.0, 4.0]\n";
    v.expected = {at_line(v.text, "outline = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]"), "'region[0].outline'",
                  "edge 1"};
  }
  SUBCASE("2D: a gauge outside the region") {
    v.text = region_case + "[[gauge]]\nname = \"g\"\nregion = \"basin\"\nx = 20.0\ny = 5.0\n";
    v.expected = {at_line(v.text, "x = 20.0"), "'gauge[0].x'", "outside the region"};
  }
  SUBCASE("2D: a wall kind that does not exist") {
    v.text = replaced(region_case, "spacing = 0.5\n", "spacing = 0.5\nwall = \"repelent\"\n");
    v.expected = {at_line(v.text, "wall = \"repelent\""), "'region[0].wall'", "'dummy'", "'mirror'", "'repellent'"};
  }
  SUBCASE("2D: particle shifting without the depth's consistency") {
    v.text = region_case + "[physics]\nshifting_2d = 1.0\n";
    v.expected = {at_line(v.text, "shifting_2d = 1.0"), "'physics.shifting_2d'", "depth_consistency_2d > 0"};
  }
  SUBCASE("2D: a repellent wall with no slip (repellent walls are free slip only)") {
    v.text = replaced(region_case, "spacing = 0.5\n", "spacing = 0.5\nwall = \"repellent\"\nslip = \"no_slip\"\n");
    v.expected = {at_line(v.text, "slip = \"no_slip\""), "'region[0].slip'", "free slip only"};
  }

  // 1D-2D interfaces: what they join must exist and match.
  const std::string coupled_case = region_case +
                                   "[[reach]]\nname = \"r\"\ncentreline = [[-10.0, 5.0], [0.0, 5.0]]\nspacing = 0.5\n"
                                   "[[reach.station]]\nshape = \"rectangular\"\nbottom_width = 4.0\n"
                                   "[[reach.initial]]\ndepth = 1.0\n"
                                   "[[interface]]\nname = \"i\"\nreach = \"r\"\nend = \"downstream\"\nregion = \"basin\"\nedge = 3\n";
  SUBCASE("interface: the reach's section does not match the edge") {
    v.text = coupled_case;
    v.expected = {at_line(v.text, "edge = 3"), "'interface[0].edge'", "4 m wide", "10 m long"};
  }
  SUBCASE("interface: a reach that does not exist") {
    v.text = replaced(coupled_case, "reach = \"r\"\nend", "reach = \"q\"\nend");
    v.expected = {at_line(v.text, "reach = \"q\""), "'interface[0].reach'", "'q'"};
  }

  if (!v.no_file) box.write_case(v.text);
  const fs::path out = box.path("must_not_appear");

  std::vector<std::string> check_args = {"check", label};
  check_args.insert(check_args.end(), v.extra.begin(), v.extra.end());
  const Result checked = box.run(check_args);
  show("check", checked);
  CHECK(checked.exit_code == exit_bad_input);

  std::vector<std::string> run_args = {"run", label, "--quiet", "--out", out.string()};
  run_args.insert(run_args.end(), v.extra.begin(), v.extra.end());
  const Result r = box.run(run_args);
  show("run", r);
  CHECK(r.exit_code == exit_bad_input);
  CHECK(contains(r.err, "bad input"));
  for (const auto& part : v.expected) {
    CHECK_MESSAGE(contains(r.err, part), "the message does not contain '" << part << "'");
    CHECK_MESSAGE(contains(checked.err, part), "the check message does not contain '" << part << "'");
  }
  CHECK_MESSAGE(!fs::exists(out), "bad input created the output folder " << out.string());
  CHECK_FALSE(fs::exists(out / "summary.json"));
  CHECK_FALSE(fs::exists(box.path("out")));
  CHECK(r.out.empty());
}

TEST_CASE("usage errors exit 2 and print the usage") {
  require_cli();
  Sandbox box;
  const std::string file = box.write_case(base_case).string();
  const std::string out = box.path("must_not_appear").string();
  std::vector<std::string> args;
  std::string expected;

  SUBCASE("no command") { expected = "no command"; }
  SUBCASE("unknown command") {
    args = {"frobnicate", file};
    expected = "'frobnicate'";
  }
  SUBCASE("unknown option") {
    args = {"run", file, "--out", out, "--bogus"};
    expected = "'--bogus'";
  }
  SUBCASE("option of another command") {
    args = {"check", file, "--quiet"};
    expected = "'--quiet'";
  }
  SUBCASE("run without CASE.toml") {
    args = {"run", "--out", out};
    expected = "CASE.toml";
  }
  SUBCASE("check without CASE.toml") {
    args = {"check"};
    expected = "CASE.toml";
  }
  SUBCASE("--threads 0") {
    args = {"run", file, "--out", out, "--threads", "0"};
    expected = "--threads";
  }
  SUBCASE("--threads not a number") {
    args = {"run", file, "--out", out, "--threads", "many"};
    expected = "--threads";
  }
  SUBCASE("--out without a value") {
    args = {"run", file, "--out"};
    expected = "--out";
  }

  const Result r = box.run(args);
  show("sphswe", r);
  CHECK(r.exit_code == exit_bad_input);
  CHECK(contains(r.err, expected));
  CHECK(contains(r.err, "usage"));
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("--help on each command exits 0 and prints its usage") {
  require_cli();
  Sandbox box;
  std::vector<std::string> args;
  std::string expected;
  SUBCASE("sphswe --help") {
    args = {"--help"};
    expected = "usage:";
  }
  SUBCASE("run --help") {
    args = {"run", "--help"};
    expected = "usage: sphswe run CASE.toml";
  }
  SUBCASE("check --help") {
    args = {"check", "--help"};
    expected = "usage: sphswe check CASE.toml";
  }
  SUBCASE("schema --help") {
    args = {"schema", "--help"};
    expected = "usage: sphswe schema";
  }
  const Result r = box.run(args);
  show("help", r);
  CHECK(r.exit_code == exit_ok);
  CHECK(contains(r.out, expected));
  CHECK(r.err.empty());
}

TEST_CASE("a numerical failure exits 3, names a particle, keeps the output and a failed summary") {
  require_cli();
  Sandbox box;
  const fs::path file = box.write_case(base_case);
  const fs::path out = box.path("result");
  // The first stable dt (about 0.2 s here) is far below min_dt: a time-step collapse at t = 0.
  const Result r = box.run({"run", file.string(), "--quiet", "--out", out.string(), "--set", "time.min_dt=1e3"});
  show("run with time.min_dt=1e3", r);
  CHECK(r.exit_code == exit_numerical);
  CHECK(contains(r.err, "particle"));
  CHECK(contains(r.err, "t = "));
  CHECK(contains(r.err, "min_dt"));
  CHECK(fs::is_regular_file(out / "ledger.csv"));
  CHECK(fs::is_regular_file(out / "probes" / "gauge_dam.csv"));
  REQUIRE(fs::is_regular_file(out / "summary.json"));
  const std::string summary = read_text(out / "summary.json");
  MESSAGE("summary.json:\n" << summary);
  CHECK_FALSE(contains(summary, "completed"));
  CHECK(json_string(summary, "status") == "numerical_failure");
  CHECK(contains(json_string(summary, "message"), "particle"));
}

TEST_CASE("--set time.end changes the simulated time in summary.json") {
  require_cli();
  Sandbox box;
  const fs::path file = box.write_case(base_case);
  const Result r = box.run({"run", file.string(), "--quiet", "--out", box.path("short").string(), "--set", "time.end=0.2"});
  show("run --set time.end=0.2", r);
  REQUIRE(r.exit_code == exit_ok);
  const std::string summary = read_text(box.path("short") / "summary.json");
  MESSAGE("summary.json:\n" << summary);
  CHECK(json_string(summary, "status") == "completed");
  CHECK(json_number(summary, "simulated_time_s") == doctest::Approx(0.2));
}

TEST_CASE("a stale summary.json is removed when a later run into the same folder fails numerically") {
  require_cli();
  Sandbox box;
  const fs::path file = box.write_case(base_case);
  const fs::path out = box.path("result");
  const Result good = box.run({"run", file.string(), "--quiet", "--out", out.string()});
  show("first run", good);
  REQUIRE(good.exit_code == exit_ok);
  REQUIRE(json_string(read_text(out / "summary.json"), "status") == "completed");

  const Result bad = box.run({"run", file.string(), "--quiet", "--out", out.string(), "--set", "time.min_dt=1e3"});
  show("second run", bad);
  CHECK(bad.exit_code == exit_numerical);
  if (fs::exists(out / "summary.json")) {
    const std::string summary = read_text(out / "summary.json");
    MESSAGE("summary.json after the failed run:\n" << summary);
    CHECK_FALSE(contains(summary, "completed"));
    CHECK(json_string(summary, "status") == "numerical_failure");
  }
}

TEST_CASE("a later run into the same folder leaves no probe file of the run before that it does not write") {
  require_cli();
  Sandbox box;
  const fs::path out = box.path("result");
  const Result first = box.run({"run", box.write_case(base_case).string(), "--quiet", "--out", out.string()});
  show("first run", first);
  REQUIRE(first.exit_code == exit_ok);
  REQUIRE(fs::exists(out / "probes" / "gauge_dam.csv"));
  write_text(out / "probes" / "notes.txt", "the user's own file");
  // The same case without its gauge.
  const std::string without_gauge = std::regex_replace(base_case, std::regex("\\[\\[gauge\\]\\][^\\[]*"), "");
  REQUIRE(without_gauge.find("[[gauge]]") == std::string::npos);
  const Result second = box.run({"run", box.write_case(without_gauge).string(), "--quiet", "--out", out.string()});
  show("second run", second);
  REQUIRE(second.exit_code == exit_ok);
  CHECK_FALSE(fs::exists(out / "probes" / "gauge_dam.csv"));
  bool profile = false;
  for (const auto& entry : fs::directory_iterator(out / "probes")) profile |= entry.path().filename().string().starts_with("profile_centreline");
  CHECK(profile);
  CHECK(fs::exists(out / "probes" / "notes.txt"));
}

}  // TEST_SUITE

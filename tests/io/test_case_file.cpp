// The case-file loader: schema validation, error messages, --set overrides and the
// resolved outputs (listing, key/values, TOML round trip, Markdown reference).
#include <doctest/doctest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "sphswe/core/error.hpp"
#include "support/temp_dir.hpp"
#include "sphswe/io/case_file.hpp"

namespace fs = std::filesystem;
using namespace sphswe::io;

namespace {

TableSpec test_schema() {
  return TableSpec{
      .description = "A test case.",
      .keys = {string_key("scheme", "time integrator", "verlet").one_of({"verlet", "euler"}),
               string_key("bathymetry", "bed elevation file, relative to the case file", "bed.csv")},
      .tables = {{.name = "case",
                  .description = "case identification",
                  .keys = {string_key("name", "case name")},
                  .required = true},
                 {.name = "time",
                  .description = "time stepping",
                  .keys = {real_key("end", "s", "simulated end time").above(0),
                           real_key("cfl", "1", "Courant number", 0.8).range(0, 1),
                           real_key("output_interval", "s", "time between outputs", 1.0).above(0)}},
                 {.name = "inflow",
                  .description = "upstream boundary",
                  .keys = {pair_list_key("hydrograph", "s, m^3/s", "discharge over time", {{0, 0}, {10, 5}}),
                           real_list_key("weights", "1", "blending weights", {}).at_least(0),
                           integer_key("substeps", "1", "sub-steps per step", 1).range(1, 16),
                           bool_key("enabled", "use the inflow", true),
                           string_list_key("tags", "labels", {"a"})}}},
      .table_arrays = {{.name = "gauge",
                        .description = "water-level gauges",
                        .keys = {string_key("name", "gauge name"), real_key("x", "m", "x position"),
                                 real_key("y", "m", "y position", 0.0)}}},
  };
}

/// Temp folders of this test file.
struct TempDir : sphswe::testing::TempDir {
  TempDir() : sphswe::testing::TempDir("sphswe_case_file") {}
};

const std::string valid_case = R"(# line 1
scheme = "euler"

[case]
name = "dam"

[time]
end = 20

[[gauge]]
name = "g0"
x = 1.5

[[gauge]]
name = "g1"
x = 2
y = -1
)";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The InputError message of `action`, or a marker that makes every substring check fail.
template <class Action>
std::string input_error(Action&& action) {
  try {
    action();
  } catch (const sphswe::InputError& e) {
    return e.what();
  }
  return "<no InputError thrown>";
}

std::string load_error(const std::string& text, const std::vector<std::string>& overrides = {}) {
  TempDir dir;
  const fs::path file = dir.write("case.toml", text);
  return input_error([&] { load_case(file, test_schema(), overrides); });
}

}  // namespace

TEST_CASE("a valid file resolves values and defaults") {
  TempDir dir;
  const CaseFile loaded = load_case(dir.write("case.toml", valid_case), test_schema());
  const Params& root = loaded.root;
  CHECK(root.string("scheme") == "euler");
  CHECK(root.table("case").string("name") == "dam");
  const Params time = root.table("time");
  CHECK(time.real("end") == 20.0);  // an integer is accepted for a real key
  CHECK(time.real("cfl") == 0.8);
  CHECK(time.was_given("end"));
  CHECK_FALSE(time.was_given("cfl"));
  CHECK(root.has_table("time"));
  CHECK_FALSE(root.has_table("inflow"));
  const Params inflow = root.table("inflow");  // absent: every key defaulted
  CHECK(inflow.pairs("hydrograph") == std::vector<std::array<double, 2>>{{0, 0}, {10, 5}});
  CHECK(inflow.reals("weights").empty());
  CHECK(inflow.integer("substeps") == 1);
  CHECK(inflow.boolean("enabled"));
  CHECK(inflow.strings("tags") == std::vector<std::string>{"a"});
  const auto gauges = root.table_array("gauge");
  REQUIRE(gauges.size() == 2);
  CHECK(gauges[0].string("name") == "g0");
  CHECK(gauges[0].real("y") == 0.0);
  CHECK(gauges[1].real("x") == 2.0);
  CHECK(gauges[1].real("y") == -1.0);
  CHECK(gauges[1].path() == "gauge[1]");
  CHECK(time.path() == "time");
}

TEST_CASE("asking for an undeclared key or the wrong kind is a logic error") {
  TempDir dir;
  const CaseFile loaded = load_case(dir.write("case.toml", valid_case), test_schema());
  CHECK_THROWS_AS(loaded.root.table("time").real("ned"), std::logic_error);
  CHECK_THROWS_AS(loaded.root.table("time").integer("end"), std::logic_error);
  CHECK_THROWS_AS(loaded.root.table("gauge"), std::logic_error);
  CHECK_THROWS_AS(Params().real("x"), std::logic_error);
}

TEST_CASE("unknown keys name the key and line and suggest the near key") {
  SUBCASE("top level") {
    const std::string m = load_error("shceme = \"euler\"\n[case]\nname = \"x\"\n[time]\nend = 1\n");
    CHECK_MESSAGE(contains(m, "case.toml:1: unknown key 'shceme'"), m);
    CHECK_MESSAGE(contains(m, "did you mean 'scheme'?"), m);
  }
  SUBCASE("nested") {
    const std::string m = load_error("[case]\nname = \"x\"\n[time]\nend = 1\nned = 2\n");
    CHECK_MESSAGE(contains(m, "case.toml:5: unknown key 'time.ned' (expected one of: end, cfl, output_interval)"), m);
    CHECK_MESSAGE(contains(m, "did you mean 'end'?"), m);
  }
  SUBCASE("inside an array of tables") {
    const std::string m = load_error(valid_case + "nmae = \"g2\"\n");
    CHECK_MESSAGE(contains(m, "case.toml:18: unknown key 'gauge[1].nmae'"), m);
    CHECK_MESSAGE(contains(m, "did you mean 'name'?"), m);
  }
  SUBCASE("a key of another table") {
    const std::string m = load_error("cfl = 0.5\n[case]\nname = \"x\"\n[time]\nend = 1\n");
    CHECK_MESSAGE(contains(m, "case.toml:1: unknown key 'cfl'"), m);
    CHECK_MESSAGE(contains(m, "is a key of [time]"), m);
  }
}

TEST_CASE("wrong types name the key, the line and what was expected") {
  const std::string m = load_error("[case]\nname = \"x\"\n[time]\nend = \"long\"\n");
  CHECK_MESSAGE(contains(m, "case.toml:4: key 'time.end' must be a real number (s), got a string"), m);
  const std::string real_for_integer = load_error(valid_case + "[inflow]\nsubsteps = 2.5\n");
  CHECK_MESSAGE(contains(real_for_integer, "key 'inflow.substeps' must be an integer"), real_for_integer);
  CHECK_MESSAGE(contains(real_for_integer, "got a real number"), real_for_integer);
  const std::string pair = load_error(valid_case + "[inflow]\nhydrograph = [[0, 0], [1, 2, 3]]\n");
  CHECK_MESSAGE(contains(pair, ":19: key 'inflow.hydrograph[1]' must be a pair [a, b]"), pair);
  const std::string table = load_error("time = 3\n[case]\nname = \"x\"\n");
  CHECK_MESSAGE(contains(table, "case.toml:1: key 'time' must be a table"), table);
  const std::string array = load_error("[case]\nname = \"x\"\n[time]\nend = 1\n[gauge]\nname = \"g\"\n");
  CHECK_MESSAGE(contains(array, "case.toml:5: key 'gauge' must be an array of tables [[gauge]]"), array);
}

TEST_CASE("missing required keys and tables") {
  const std::string key = load_error("[case]\nname = \"x\"\n\n[time]\ncfl = 0.5\n");
  CHECK_MESSAGE(contains(key, "case.toml:4: missing required key 'time.end' (real, s: simulated end time)"), key);
  const std::string absent_table = load_error("[case]\nname = \"x\"\n");
  CHECK_MESSAGE(contains(absent_table, "missing required key 'time.end'"), absent_table);
  const std::string table = load_error("[time]\nend = 1\n");
  CHECK_MESSAGE(contains(table, "case.toml: missing required table [case] (case identification)"), table);
  const std::string in_array = load_error(valid_case + "[[gauge]]\nx = 3\n");
  CHECK_MESSAGE(contains(in_array, "case.toml:18: missing required key 'gauge[2].name' (string: gauge name)"), in_array);
}

TEST_CASE("malformed TOML names the file and the line") {
  const std::string m = load_error("[case]\nname = \"x\"\nend = = 2\n");
  CHECK_MESSAGE(contains(m, "case.toml:3: invalid TOML"), m);
  CHECK_MESSAGE(contains(m, "end = = 2"), m);
  const std::string duplicate = load_error("[case]\nname = \"x\"\nname = \"y\"\n");
  CHECK_MESSAGE(contains(duplicate, "invalid TOML"), duplicate);
}

TEST_CASE("a missing case file cannot be opened") {
  TempDir dir;
  const fs::path missing = dir.path / "nope.toml";
  const std::string m = input_error([&] { load_case(missing, test_schema()); });
  CHECK_MESSAGE(contains(m, "case file '" + missing.string() + "': cannot be opened"), m);
}

TEST_CASE("existing_file resolves relative to the case file and reports a missing one") {
  TempDir dir;
  const CaseFile defaulted = load_case(dir.write("case.toml", valid_case), test_schema());
  const std::string m = input_error([&] { defaulted.root.existing_file("bathymetry"); });
  CHECK_MESSAGE(contains(m, "key 'bathymetry': file 'bed.csv'"), m);
  CHECK_MESSAGE(contains(m, "does not exist"), m);

  const std::string given = "bathymetry = \"data/bed.csv\"\n" + valid_case;
  const CaseFile loaded = load_case(dir.write("case2.toml", given), test_schema());
  const std::string at_line = input_error([&] { loaded.root.existing_file("bathymetry"); });
  CHECK_MESSAGE(contains(at_line, "case2.toml:1: key 'bathymetry': file 'data/bed.csv'"), at_line);
  fs::create_directories(dir.path / "data");
  dir.write("data/bed.csv", "0,0\n");
  CHECK(loaded.root.existing_file("bathymetry") == dir.path / "data" / "bed.csv");
}

TEST_CASE("fail reports later physics checks at the key's line") {
  TempDir dir;
  const CaseFile loaded = load_case(dir.write("case.toml", valid_case), test_schema());
  const auto gauges = loaded.root.table_array("gauge");
  const std::string m = input_error([&] { gauges[1].fail("x", "lies outside the domain"); });
  CHECK_MESSAGE(contains(m, "case.toml:16: key 'gauge[1].x': lies outside the domain"), m);
  const std::string table = input_error([&] { gauges[1].fail("", "is too close to gauge[0]"); });
  CHECK_MESSAGE(contains(table, "case.toml:14: table 'gauge[1]': is too close to gauge[0]"), table);
}

TEST_CASE("range and choice violations") {
  const std::string cfl = load_error("[case]\nname = \"x\"\n[time]\nend = 1\ncfl = 1.5\n");
  CHECK_MESSAGE(contains(cfl, "case.toml:5: key 'time.cfl' must be <= 1 (got 1.5)"), cfl);
  const std::string end = load_error("[case]\nname = \"x\"\n[time]\nend = 0\n");
  CHECK_MESSAGE(contains(end, "case.toml:4: key 'time.end' must be > 0 (got 0)"), end);
  const std::string element = load_error(valid_case + "[inflow]\nweights = [1, -1]\n");
  CHECK_MESSAGE(contains(element, "key 'inflow.weights[1]' must be >= 0 (got -1)"), element);
  const std::string scheme = load_error("scheme = \"rk4\"\n" + valid_case.substr(valid_case.find("[case]")));
  CHECK_MESSAGE(contains(scheme, "case.toml:1: key 'scheme' must be one of 'verlet', 'euler' (got 'rk4')"), scheme);
}

TEST_CASE("--set overrides are applied before validation") {
  TempDir dir;
  const fs::path file = dir.write("case.toml", valid_case);
  SUBCASE("a real, an unquoted string and array-of-tables elements") {
    const CaseFile loaded = load_case(
        file, test_schema(),
        {"time.end=30", "case.name=dam break", "gauge[1].x=3", "gauge.0.y = 2.5", "inflow.hydrograph=[[0,1],[5,2]]"});
    CHECK(loaded.root.table("time").real("end") == 30.0);
    CHECK(loaded.root.table("case").string("name") == "dam break");
    CHECK(loaded.root.table_array("gauge")[1].real("x") == 3.0);
    CHECK(loaded.root.table_array("gauge")[0].real("y") == 2.5);
    CHECK(loaded.root.has_table("inflow"));
    CHECK(loaded.root.table("inflow").pairs("hydrograph") == std::vector<std::array<double, 2>>{{0, 1}, {5, 2}});
    CHECK(loaded.root.table("inflow").was_given("hydrograph"));
    const std::string m = input_error([&] { loaded.root.table("time").fail("end", "is too short"); });
    CHECK_MESSAGE(contains(m, "--set time.end=30: key 'time.end': is too short"), m);
  }
  SUBCASE("a quoted string keeps TOML quoting rules") {
    const CaseFile loaded = load_case(file, test_schema(), {"case.name=\"a \\\"b\\\"\""});
    CHECK(loaded.root.table("case").string("name") == "a \"b\"");
  }
  SUBCASE("errors") {
    const auto set_error = [&](const std::string& text) {
      return input_error([&] { load_case(file, test_schema(), {text}); });
    };
    const std::string unknown = set_error("time.ned=1");
    CHECK_MESSAGE(contains(unknown, "--set time.ned=1: unknown key 'time.ned'"), unknown);
    CHECK_MESSAGE(contains(unknown, "did you mean 'end'?"), unknown);
    const std::string bad_value = set_error("time.end=abc");
    CHECK_MESSAGE(contains(bad_value, "--set time.end=abc: key 'time.end' must be a real number (s)"), bad_value);
    const std::string wrong_type = set_error("time.end=\"abc\"");
    CHECK_MESSAGE(contains(wrong_type, "--set time.end=\"abc\": key 'time.end' must be a real number (s), got a string"),
                  wrong_type);
    const std::string out_of_range = set_error("time.cfl=2");
    CHECK_MESSAGE(contains(out_of_range, "--set time.cfl=2: key 'time.cfl' must be <= 1 (got 2)"), out_of_range);
    const std::string no_equals = set_error("time.end");
    CHECK_MESSAGE(contains(no_equals, "--set time.end: expected KEY=VALUE"), no_equals);
    const std::string past_end = set_error("gauge[2].x=1");
    CHECK_MESSAGE(contains(past_end, "--set gauge[2].x=1: there is no gauge[2]; the case file has 2 [[gauge]] entries"),
                  past_end);
    const std::string table = set_error("time=3");
    CHECK_MESSAGE(contains(table, "'time' is a table"), table);
    const std::string malformed = set_error("time..end=3");
    CHECK_MESSAGE(contains(malformed, "malformed key"), malformed);
  }
}

TEST_CASE("resolved_toml loads back to the same values") {
  TempDir dir;
  const CaseFile first = load_case(dir.write("case.toml", valid_case), test_schema(),
                                   {"case.name=say \"hi\"\tnow", "inflow.weights=[0.1, 1e-30, 3]"});
  const std::string text = first.resolved_toml();
  const CaseFile second = load_case(dir.write("resolved.toml", text), test_schema());
  CHECK_MESSAGE(first.resolved_key_values() == second.resolved_key_values(), text);
  CHECK(second.root.table("case").string("name") == "say \"hi\"\tnow");
  CHECK(second.root.table_array("gauge").size() == 2);
}

TEST_CASE("resolved_key_values are flat and plain") {
  TempDir dir;
  const CaseFile loaded = load_case(dir.write("case.toml", valid_case), test_schema());
  const auto values = loaded.resolved_key_values();
  const auto has = [&](const std::string& key, const std::string& value) {
    return std::find(values.begin(), values.end(), std::pair{key, value}) != values.end();
  };
  CHECK(has("time.end", "20"));
  CHECK(has("time.cfl", "0.8"));
  CHECK(has("case.name", "dam"));
  CHECK(has("gauge[1].x", "2"));
  CHECK(has("inflow.hydrograph", "[[0, 0], [10, 5]]"));
}

TEST_CASE("resolved_listing shows units and where each value came from") {
  TempDir dir;
  const CaseFile loaded = load_case(dir.write("case.toml", valid_case), test_schema(), {"time.cfl=0.5"});
  const std::string listing = loaded.resolved_listing();
  CHECK_MESSAGE(contains(listing, "[time]\n"), listing);
  CHECK_MESSAGE(contains(listing, "time.end = 20.0"), listing);
  CHECK_MESSAGE(contains(listing, "[s]"), listing);
  CHECK_MESSAGE(contains(listing, "(file line 8)"), listing);
  CHECK_MESSAGE(contains(listing, "time.output_interval = 1.0"), listing);
  CHECK_MESSAGE(contains(listing, "(default)"), listing);
  CHECK_MESSAGE(contains(listing, "(--set)"), listing);
  CHECK_MESSAGE(contains(listing, "gauge[1].y = -1.0"), listing);
}

TEST_CASE("the Markdown reference lists every table and key") {
  const std::string md = schema_reference_markdown(test_schema());
  for (const char* key : {"scheme", "bathymetry", "name", "end", "cfl", "output_interval", "hydrograph", "weights",
                          "substeps", "enabled", "tags", "x", "y"})
    CHECK_MESSAGE(contains(md, std::string("| `") + key + "` |"), key);
  CHECK_MESSAGE(contains(md, "## `[time]`"), md);
  CHECK_MESSAGE(contains(md, "## `[[gauge]]`"), md);
  CHECK_MESSAGE(contains(md, "| `end` | real | s | required | > 0 | simulated end time |"), md);
  CHECK_MESSAGE(contains(md, "| `cfl` | real | 1 | `0.8` | [0, 1] | Courant number |"), md);
  CHECK_MESSAGE(contains(md, "`verlet`, `euler`"), md);
}

TEST_CASE("an inconsistent schema is a logic error") {
  TableSpec bad{.keys = {real_key("cfl", "1", "Courant number", 2.0).range(0, 1)}};
  TempDir dir;
  CHECK_THROWS_AS(load_case(dir.write("case.toml", ""), bad), std::logic_error);
}

#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "sphswe/io/json_writer.hpp"

using sphswe::JsonObject;
using sphswe::json_quote;

namespace {

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::filesystem::path fresh_dir(const char* name) {
  auto dir = std::filesystem::temp_directory_path() / ("sphswe_test_json_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("json_quote escapes quotes, backslashes and control characters") {
  CHECK(json_quote("plain") == "\"plain\"");
  CHECK(json_quote("say \"hi\"") == R"("say \"hi\"")");
  CHECK(json_quote("C:\\path") == R"("C:\\path")");
  CHECK(json_quote("a\nb\tc\rd\be\ff") == R"("a\nb\tc\rd\be\ff")");
  CHECK(json_quote(std::string("nul\0x", 5)) == R"("nul\u0000x")");
  CHECK(json_quote("\x01\x1f") == R"("\u0001\u001f")");
  CHECK(json_quote("caf\xc3\xa9 / ok") == "\"caf\xc3\xa9 / ok\"");  // UTF-8 and '/' pass through
}

TEST_CASE("values of every kind, compact and indented") {
  JsonObject obj;
  obj.set("case", "bend180").set("particles_2d", 15238).set("wall_time_s", 12.5).set("ok", true);
  obj.set("big", std::uint64_t{18446744073709551615u}).set("negative", -7).set_null("nothing");
  CHECK(obj.dump(-1) ==
        R"({"case":"bend180","particles_2d":15238,"wall_time_s":12.5,"ok":true,"big":18446744073709551615,)"
        R"("negative":-7,"nothing":null})");
  JsonObject small;
  small.set("a", 1);
  CHECK(small.dump() == "{\n  \"a\": 1\n}");
  CHECK(JsonObject{}.dump() == "{}");
}

TEST_CASE("doubles round-trip and non-finite values become null") {
  JsonObject obj;
  obj.set("third", 1.0 / 3.0).set("tiny", 5e-324).set("nan", std::nan("")).set("inf",
                                                                                  std::numeric_limits<double>::infinity());
  const std::string text = obj.dump(-1);
  const auto start = text.find("\"third\":") + 8;
  CHECK(std::stod(text.substr(start, text.find(',', start) - start)) == 1.0 / 3.0);
  CHECK(text.find("\"tiny\":5e-324") != std::string::npos);
  CHECK(text.find("\"nan\":null") != std::string::npos);
  CHECK(text.find("\"inf\":null") != std::string::npos);
}

TEST_CASE("setting a key again replaces it in place") {
  JsonObject obj;
  obj.set("a", 1).set("b", 2).set("a", "one");
  CHECK(obj.size() == 2);
  CHECK(obj.contains("b"));
  CHECK_FALSE(obj.contains("c"));
  CHECK(obj.dump(-1) == R"({"a":"one","b":2})");
}

TEST_CASE("nested objects are copies and indent one level deeper") {
  JsonObject inner;
  inner.set("2d", 15238).set("1d", 120);
  JsonObject outer;
  outer.set("case", "bend180").set_object("particles", inner);
  inner.set("2d", 0);  // later changes to the source do not show
  JsonObject deepest;
  deepest.set("k", "v");
  JsonObject middle;
  middle.set_object("deep", deepest);
  outer.set_object("nest", middle);
  CHECK(outer.dump() ==
        "{\n"
        "  \"case\": \"bend180\",\n"
        "  \"particles\": {\n"
        "    \"2d\": 15238,\n"
        "    \"1d\": 120\n"
        "  },\n"
        "  \"nest\": {\n"
        "    \"deep\": {\n"
        "      \"k\": \"v\"\n"
        "    }\n"
        "  }\n"
        "}");
}

TEST_CASE("write_atomically leaves the file and no .tmp") {
  const auto dir = fresh_dir("atomic");
  const auto path = dir / "summary.json";
  JsonObject obj;
  obj.set("key \"quoted\"", "value\\with\nescapes");
  obj.write_atomically(path);
  CHECK(read_file(path) == "{\n  \"key \\\"quoted\\\"\": \"value\\\\with\\nescapes\"\n}\n");
  CHECK_FALSE(std::filesystem::exists(dir / "summary.json.tmp"));

  obj.set("second", 2);  // overwrite an existing file
  obj.write_atomically(path, -1);
  CHECK(read_file(path) == "{\"key \\\"quoted\\\"\":\"value\\\\with\\nescapes\",\"second\":2}\n");
  CHECK_FALSE(std::filesystem::exists(dir / "summary.json.tmp"));

  // An impossible target throws with the path and leaves nothing behind.
  const auto bad = dir / "no_such_folder" / "summary.json";
  try {
    obj.write_atomically(bad);
    FAIL("expected an exception");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find(bad.string()) != std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

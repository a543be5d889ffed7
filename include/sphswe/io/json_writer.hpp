#pragma once
// A tiny JSON object writer for summary.json: strings, numbers, booleans, null and nested
// objects, keys kept in insertion order. No parser, no dependency.
//
//   JsonObject particles;
//   particles.set("2d", 15238);
//   JsonObject summary;
//   summary.set("case", "bend180").set("wall_time_s", 12.5).set_object("particles", particles);
//   summary.write_atomically(out_dir / "summary.json");
//
// Doubles are printed with the shortest text that reads back to the same value; NaN and
// infinities (which JSON cannot express) are written as null.
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace sphswe {

class JsonObject {
 public:
  /// Each setter replaces an existing key in place (keeping its position) or appends it.
  JsonObject& set(std::string_view key, std::string_view value);
  JsonObject& set(std::string_view key, const char* value) { return set(key, std::string_view(value)); }
  JsonObject& set(std::string_view key, const std::string& value) { return set(key, std::string_view(value)); }
  JsonObject& set(std::string_view key, bool value);
  JsonObject& set(std::string_view key, double value);
  template <std::integral T>
    requires(!std::same_as<T, bool>)
  JsonObject& set(std::string_view key, T value) {
    if constexpr (std::is_signed_v<T>)
      return set_value(key, static_cast<std::int64_t>(value));
    else
      return set_value(key, static_cast<std::uint64_t>(value));
  }
  JsonObject& set(std::string_view key, float value) { return set(key, static_cast<double>(value)); }
  JsonObject& set_null(std::string_view key);
  /// Stores a copy of `value` (later changes to `value` do not show).
  JsonObject& set_object(std::string_view key, const JsonObject& value);

  bool contains(std::string_view key) const noexcept;
  std::size_t size() const noexcept { return members_.size(); }
  bool empty() const noexcept { return members_.empty(); }

  /// The JSON text; `indent` spaces per level, or a single line when indent < 0.
  std::string dump(int indent = 2) const;
  /// Writes dump() plus a newline to `path` via `path`.tmp and a rename, so a reader never
  /// sees a half-written file. Throws std::runtime_error naming the path on failure.
  void write_atomically(const std::filesystem::path& path, int indent = 2) const;

 private:
  using Value = std::variant<std::nullptr_t, bool, std::int64_t, std::uint64_t, double, std::string,
                             std::shared_ptr<const JsonObject>>;
  JsonObject& set_value(std::string_view key, Value value);
  void dump_to(std::string& out, int indent, int depth) const;

  std::vector<std::pair<std::string, Value>> members_;
};

/// `s` as a JSON string literal, quotes included (", \, and control characters escaped;
/// other bytes, UTF-8 included, pass through unchanged).
std::string json_quote(std::string_view s);

/// Writes `content` to `path`.tmp, then renames it over `path` (atomic on POSIX file
/// systems). Throws std::runtime_error naming the path; the .tmp file is removed on failure.
void write_text_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace sphswe

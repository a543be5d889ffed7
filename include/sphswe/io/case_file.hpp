#pragma once
// Loading a TOML case file against a TableSpec: every table is checked (unknown keys,
// types, bounds, choices, required keys), command-line overrides (--set a.b=value) are
// applied first with the same checks, and every error is an InputError naming the file,
// the line and the full key. The result is a tree of resolved parameters with defaults
// filled in, which can be listed, written back as TOML and flattened for result.h5.
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sphswe/io/case_schema.hpp"

namespace sphswe::io {

namespace detail {
struct ResolvedTable;
struct ResolvedCase;
}  // namespace detail

struct CaseFile;

/// A view of one validated table with defaults filled in. Cheap to copy; keeps the loaded
/// case alive. Asking for a key the schema does not declare, or as the wrong kind, is a
/// programming error and throws std::logic_error.
class Params {
 public:
  Params() = default;  ///< an empty view; every accessor throws std::logic_error

  double real(std::string_view key) const;
  long long integer(std::string_view key) const;
  bool boolean(std::string_view key) const;
  const std::string& string(std::string_view key) const;
  std::vector<double> reals(std::string_view key) const;
  std::vector<std::array<double, 2>> pairs(std::string_view key) const;
  std::vector<std::string> strings(std::string_view key) const;

  /// Whether the sub-table appears in the file (or was created by --set).
  bool has_table(std::string_view name) const;
  /// The sub-table, with defaults filled in even if it is absent.
  Params table(std::string_view name) const;
  /// The elements of an array of tables, in file order; empty if absent.
  std::vector<Params> table_array(std::string_view name) const;

  /// Whether the key was present in the file or set by --set (rather than defaulted).
  bool was_given(std::string_view key) const;
  /// A string key taken as a path relative to the case file's folder; throws InputError
  /// naming the file, line and key if no such file exists.
  std::filesystem::path existing_file(std::string_view key) const;
  /// Throws InputError "FILE:LINE: key 'reach[0].manning': <what>" for checks made after
  /// loading (e.g. a polyline that is too short). An empty key names the table itself.
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  /// "reach[0]", "time", "" for the root: for messages.
  std::string path() const;

 private:
  friend struct CaseFile;
  friend CaseFile load_case(const std::filesystem::path&, const TableSpec&,
                            const std::vector<std::string>&);
  Params(std::shared_ptr<const detail::ResolvedCase> loaded, const detail::ResolvedTable* table)
      : case_(std::move(loaded)), table_(table) {}
  const detail::ResolvedTable& resolved() const;

  std::shared_ptr<const detail::ResolvedCase> case_;
  const detail::ResolvedTable* table_ = nullptr;
};

struct CaseFile {
  std::filesystem::path file;
  Params root;

  /// Every resolved key, one per line, grouped by table (array-of-table elements too):
  ///   time.end = 20.0  [s]  (file line 6)
  /// with the origin "default", "file line N" or "--set". Long lists are abbreviated.
  std::string resolved_listing() const;
  /// ("time.end", "20"), ("gauge[0].name", "g1"), ...: flat, for result.h5's /parameters.
  std::vector<std::pair<std::string, std::string>> resolved_key_values() const;
  /// The resolved parameters (defaults included) as TOML text that, loaded again with the
  /// same schema, gives the same values.
  std::string resolved_toml() const;
};

/// Loads, applies `overrides` ("a.b.c=value", "gauge[1].x=3", the CLI's --set) and
/// validates. Throws InputError for any problem in the file or an override, and
/// std::logic_error if the schema itself is inconsistent (e.g. a default of the wrong kind).
CaseFile load_case(const std::filesystem::path& file, const TableSpec& schema,
                   const std::vector<std::string>& overrides = {});

/// A Markdown reference: one section per table with a row per key
/// (key | type | units | default | range/choices | description).
std::string schema_reference_markdown(const TableSpec& schema);

}  // namespace sphswe::io

#pragma once
// The typed schema of a case file: which tables and keys exist, their kinds, units,
// defaults and bounds. The engine declares it once; the loader validates against it and
// schema_reference_markdown documents it, so the reference cannot drift from the code.
//
// Declaring a schema reads like a table:
//   const TableSpec time{.name = "time", .description = "time stepping", .keys = {
//       real_key("end", "s", "simulated end time").above(0),
//       real_key("cfl", "1", "Courant number", 0.8).range(0, 1)}};
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <toml.hpp>

namespace sphswe::io {

enum class ValueKind {
  real,
  integer,
  boolean,
  string,
  real_list,
  pair_list,  ///< [[a, b], ...]: polyline points, hydrograph (t, Q), surveyed section (y, z)
  string_list,
};

struct KeySpec {
  std::string name{};         ///< leaf key name within its table
  ValueKind kind = ValueKind::real;
  std::string units{};        ///< "m", "s", "m^3/s", "1" (dimensionless), "" for strings/booleans
  std::string description{};  ///< one line
  std::optional<toml::value> default_value{};  ///< nullopt => required
  std::optional<double> min{}, max{};  ///< bounds for real/integer and every element of lists
  bool min_exclusive = false, max_exclusive = false;  ///< min/max are inclusive unless set
  std::vector<std::string> choices{};  ///< allowed strings (string, string_list), if non-empty

  /// Bound modifiers, chainable on a builder's result: real_key(...).range(0, 1).
  KeySpec& range(double lo, double hi);  ///< lo <= x <= hi
  KeySpec& at_least(double lo);          ///< x >= lo
  KeySpec& at_most(double hi);           ///< x <= hi
  KeySpec& above(double lo);             ///< x > lo
  KeySpec& below(double hi);             ///< x < hi
  KeySpec& one_of(std::vector<std::string> allowed);
};

struct TableSpec {
  std::string name{};         ///< "" for the root
  std::string description{};
  std::vector<KeySpec> keys{};
  std::vector<TableSpec> tables{};        ///< sub-tables [a.b]; absent => all defaults apply
  std::vector<TableSpec> table_arrays{};  ///< arrays of tables [[gauge]]; absent => empty
  bool required = false;                  ///< a sub-table that must be present in the file
};

// Key builders: the overload without a default declares a required key.
KeySpec real_key(std::string name, std::string units, std::string description);
KeySpec real_key(std::string name, std::string units, std::string description, double default_value);
KeySpec integer_key(std::string name, std::string units, std::string description);
KeySpec integer_key(std::string name, std::string units, std::string description,
                    long long default_value);
KeySpec bool_key(std::string name, std::string description);
KeySpec bool_key(std::string name, std::string description, bool default_value);
KeySpec string_key(std::string name, std::string description);
KeySpec string_key(std::string name, std::string description, std::string default_value);
KeySpec real_list_key(std::string name, std::string units, std::string description);
KeySpec real_list_key(std::string name, std::string units, std::string description,
                      std::vector<double> default_value);
KeySpec pair_list_key(std::string name, std::string units, std::string description);
KeySpec pair_list_key(std::string name, std::string units, std::string description,
                      std::vector<std::array<double, 2>> default_value);
KeySpec string_list_key(std::string name, std::string description);
KeySpec string_list_key(std::string name, std::string description,
                        std::vector<std::string> default_value);

/// "real", "integer", ..., "list of pairs" — the short kind name used in messages and docs.
const char* kind_name(ValueKind kind);

}  // namespace sphswe::io

#include "sphswe/io/case_file.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <variant>

#include "sphswe/core/error.hpp"

namespace sphswe::io {

namespace detail {

// Alternatives in ValueKind order, so value.index() == static_cast<size_t>(kind).
using Value = std::variant<double, long long, bool, std::string, std::vector<double>,
                           std::vector<std::array<double, 2>>, std::vector<std::string>>;
static_assert(std::variant_size_v<Value> == static_cast<std::size_t>(ValueKind::string_list) + 1);

enum class Origin { default_value, file, set };

struct ResolvedKey {
  const KeySpec* spec = nullptr;
  Value value;
  Origin origin = Origin::default_value;
  unsigned line = 0;     // in the case file, when origin == file
  std::string set_text;  // the whole --set argument, when origin == set
};

struct ResolvedTable {
  const TableSpec* spec = nullptr;
  std::string path;         // "gauge[1].sub": for messages and flat keys
  std::string toml_header;  // "gauge.sub": the header it is written under in TOML
  bool present = false;     // in the file, or created by --set
  unsigned line = 0;        // header line; 0 if unknown (root, absent, created by --set)
  std::vector<ResolvedKey> keys;                   // parallel to spec->keys
  std::vector<ResolvedTable> tables;               // parallel to spec->tables
  std::vector<std::vector<ResolvedTable>> arrays;  // parallel to spec->table_arrays
};

struct ResolvedCase {
  std::filesystem::path file;
  std::string label;  // the file as named in messages
  TableSpec schema;   // a copy, so the resolved tree never points into a caller's temporary
  ResolvedTable root;
};

}  // namespace detail

namespace {

namespace fs = std::filesystem;
using detail::Origin;
using detail::ResolvedCase;
using detail::ResolvedKey;
using detail::ResolvedTable;
using detail::Value;

// ---------------------------------------------------------------- text helpers

std::string join_key(std::string_view path, std::string_view name) {
  if (path.empty()) return std::string(name);
  std::string joined(path);
  joined += '.';
  joined += name;
  return joined;
}

std::string join(const std::vector<std::string>& parts, std::string_view separator) {
  std::string joined;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) joined += separator;
    joined += parts[i];
  }
  return joined;
}

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(first, last - first + 1));
}

bool is_bare_key(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-';
  });
}

// Shortest text that reads back to the same double.
std::string format_number(double x) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

// TOML needs a '.' or an exponent to read a number back as a float rather than an integer.
std::string format_toml_real(double x) {
  std::string text = format_number(x);
  if (text.find_first_of(".en") == std::string::npos) text += ".0";
  return text;
}

std::string quote_toml(std::string_view s) {
  std::string quoted = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': quoted += "\\\""; break;
      case '\\': quoted += "\\\\"; break;
      case '\b': quoted += "\\b"; break;
      case '\t': quoted += "\\t"; break;
      case '\n': quoted += "\\n"; break;
      case '\f': quoted += "\\f"; break;
      case '\r': quoted += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char escape[8];
          std::snprintf(escape, sizeof escape, "\\u%04x", static_cast<unsigned>(c));
          quoted += escape;
        } else {
          quoted += c;
        }
    }
  }
  return quoted + '"';
}

// Optimal-string-alignment distance: a swapped pair of letters ("ned" for "end") counts 1.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                                       std::tolower(static_cast<unsigned char>(b[j - 1]))
                                   ? 0
                                   : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

// The candidate a typo most likely meant, or "" if none is close enough to suggest.
std::string closest(std::string_view name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::string::npos;
  for (const auto& candidate : candidates) {
    const std::size_t distance = edit_distance(name, candidate);
    const std::size_t tolerance = std::max<std::size_t>(1, std::min(name.size(), candidate.size()) / 3);
    if (distance <= tolerance && distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

std::string quoted_list(const std::vector<std::string>& values) {
  std::vector<std::string> quoted;
  for (const auto& v : values) quoted.push_back("'" + v + "'");
  return join(quoted, ", ");
}

// ---------------------------------------------------------------- schema helpers

template <class Spec>
const Spec* find_named(const std::vector<Spec>& specs, std::string_view name) {
  for (const auto& spec : specs)
    if (spec.name == name) return &spec;
  return nullptr;
}

std::size_t index_of(const auto& specs, const auto* spec) {
  return static_cast<std::size_t>(spec - specs.data());
}

std::vector<std::string> declared_names(const TableSpec& spec) {
  std::vector<std::string> names;
  for (const auto& key : spec.keys) names.push_back(key.name);
  for (const auto& table : spec.tables) names.push_back(table.name);
  for (const auto& array : spec.table_arrays) names.push_back(array.name);
  return names;
}

bool declares(const TableSpec& spec, std::string_view name) {
  return find_named(spec.keys, name) || find_named(spec.tables, name) ||
         find_named(spec.table_arrays, name);
}

// "[time]", "[[gauge]]", "the top level": where a key of `name` lives, for hints.
void tables_declaring(const TableSpec& spec, const std::string& header, bool is_array,
                      std::string_view name, std::vector<std::string>& homes) {
  if (declares(spec, name))
    homes.push_back(header.empty() ? "the top level" : is_array ? "[[" + header + "]]" : "[" + header + "]");
  for (const auto& table : spec.tables) tables_declaring(table, join_key(header, table.name), false, name, homes);
  for (const auto& array : spec.table_arrays)
    tables_declaring(array, join_key(header, array.name), true, name, homes);
}

std::string units_suffix(const std::string& units) {
  if (units.empty()) return {};
  if (units == "1") return " (dimensionless)";
  return " (" + units + ")";
}

// "a real number (s)": what a key must be, for messages.
std::string describe_kind(const KeySpec& spec) {
  switch (spec.kind) {
    case ValueKind::real: return "a real number" + units_suffix(spec.units);
    case ValueKind::integer: return "an integer" + units_suffix(spec.units);
    case ValueKind::boolean: return "a boolean (true or false)";
    case ValueKind::string: return "a string";
    case ValueKind::real_list: return "a list of real numbers" + units_suffix(spec.units);
    case ValueKind::pair_list: return "a list of pairs [[a, b], ...] of real numbers" + units_suffix(spec.units);
    case ValueKind::string_list: return "a list of strings";
  }
  return "?";
}

// "(real, s: simulated end time)": a required key's summary in "missing" messages.
std::string summarise_key(const KeySpec& spec) {
  std::string summary = kind_name(spec.kind);
  if (!spec.units.empty()) summary += ", " + spec.units;
  return "(" + summary + ": " + spec.description + ")";
}

std::string type_phrase(const toml::value& v) {
  switch (v.type()) {
    case toml::value_t::boolean: return "a boolean";
    case toml::value_t::integer: return "an integer";
    case toml::value_t::floating: return "a real number";
    case toml::value_t::string: return "a string";
    case toml::value_t::offset_datetime:
    case toml::value_t::local_datetime: return "a date-time";
    case toml::value_t::local_date: return "a date";
    case toml::value_t::local_time: return "a time";
    case toml::value_t::array: return "an array";
    case toml::value_t::table: return "a table";
    case toml::value_t::empty: break;
  }
  return "nothing";
}

// ---------------------------------------------------------------- value conversion

// What is wrong with a value: `element` ("[3]", "[3][1]") narrows the key to the bad part.
struct Problem {
  std::string element;
  std::string message;
};

bool is_number(const toml::value& v) { return v.is_integer() || v.is_floating(); }

double as_number(const toml::value& v) {
  return v.is_integer() ? static_cast<double>(v.as_integer()) : v.as_floating();
}

std::string bound_text(bool exclusive, bool lower, double bound) {
  return std::string(lower ? (exclusive ? "> " : ">= ") : (exclusive ? "< " : "<= ")) + format_number(bound);
}

std::optional<Problem> check_bounds(const KeySpec& spec, double x, const std::string& element) {
  const std::string got = " (got " + format_number(x) + ")";
  if (spec.min && (spec.min_exclusive ? x <= *spec.min : x < *spec.min))
    return Problem{element, "must be " + bound_text(spec.min_exclusive, true, *spec.min) + got};
  if (spec.max && (spec.max_exclusive ? x >= *spec.max : x > *spec.max))
    return Problem{element, "must be " + bound_text(spec.max_exclusive, false, *spec.max) + got};
  return std::nullopt;
}

std::optional<Problem> check_choice(const KeySpec& spec, const std::string& s, const std::string& element) {
  if (spec.choices.empty() || std::find(spec.choices.begin(), spec.choices.end(), s) != spec.choices.end())
    return std::nullopt;
  std::string message = "must be one of " + quoted_list(spec.choices) + " (got '" + s + "')";
  if (const auto near = closest(s, spec.choices); !near.empty()) message += "; did you mean '" + near + "'?";
  return Problem{element, message};
}

std::string element_index(std::size_t i) { return "[" + std::to_string(i) + "]"; }

std::optional<Problem> convert_real(const KeySpec& spec, const toml::value& v, const std::string& element,
                                    double& out) {
  if (!is_number(v))
    return Problem{element, "must be a real number" + units_suffix(spec.units) + ", got " + type_phrase(v)};
  out = as_number(v);
  // TOML allows inf and nan; no physical parameter means either.
  if (!std::isfinite(out)) return Problem{element, "must be a finite real number, got " + format_number(out)};
  return check_bounds(spec, out, element);
}

// Checks `v` against `spec` and stores it in `out`; integers are accepted for reals.
std::optional<Problem> convert(const KeySpec& spec, const toml::value& v, Value& out) {
  const auto wrong_type = [&] { return Problem{"", "must be " + describe_kind(spec) + ", got " + type_phrase(v)}; };
  switch (spec.kind) {
    case ValueKind::real: {
      double x = 0;
      if (!is_number(v)) return wrong_type();
      if (auto problem = convert_real(spec, v, "", x)) return problem;
      out = x;
      return std::nullopt;
    }
    case ValueKind::integer: {
      if (!v.is_integer()) return wrong_type();
      const long long n = v.as_integer();
      if (auto problem = check_bounds(spec, static_cast<double>(n), "")) return problem;
      out = n;
      return std::nullopt;
    }
    case ValueKind::boolean:
      if (!v.is_boolean()) return wrong_type();
      out = v.as_boolean();
      return std::nullopt;
    case ValueKind::string: {
      if (!v.is_string()) return wrong_type();
      std::string s = v.as_string().str;
      if (auto problem = check_choice(spec, s, "")) return problem;
      out = std::move(s);
      return std::nullopt;
    }
    case ValueKind::real_list: {
      if (!v.is_array()) return wrong_type();
      std::vector<double> values;
      const auto& array = v.as_array();
      for (std::size_t i = 0; i < array.size(); ++i) {
        double x = 0;
        if (auto problem = convert_real(spec, array[i], element_index(i), x)) return problem;
        values.push_back(x);
      }
      out = std::move(values);
      return std::nullopt;
    }
    case ValueKind::pair_list: {
      if (!v.is_array()) return wrong_type();
      std::vector<std::array<double, 2>> pairs;
      const auto& array = v.as_array();
      for (std::size_t i = 0; i < array.size(); ++i) {
        const auto& item = array[i];
        if (!item.is_array() || item.as_array().size() != 2) {
          const std::string got = item.is_array() ? "an array of " + std::to_string(item.as_array().size()) + " values"
                                                  : type_phrase(item);
          return Problem{element_index(i),
                         "must be a pair [a, b] of real numbers" + units_suffix(spec.units) + ", got " + got};
        }
        std::array<double, 2> pair{};
        for (std::size_t j = 0; j < 2; ++j)
          if (auto problem = convert_real(spec, item.as_array()[j], element_index(i) + element_index(j), pair[j]))
            return problem;
        pairs.push_back(pair);
      }
      out = std::move(pairs);
      return std::nullopt;
    }
    case ValueKind::string_list: {
      if (!v.is_array()) return wrong_type();
      std::vector<std::string> strings;
      const auto& array = v.as_array();
      for (std::size_t i = 0; i < array.size(); ++i) {
        if (!array[i].is_string()) return Problem{element_index(i), "must be a string, got " + type_phrase(array[i])};
        std::string s = array[i].as_string().str;
        if (auto problem = check_choice(spec, s, element_index(i))) return problem;
        strings.push_back(std::move(s));
      }
      out = std::move(strings);
      return std::nullopt;
    }
  }
  return wrong_type();
}

// ---------------------------------------------------------------- value formatting

enum class Style {
  plain,  // for result.h5 attributes: strings bare, reals as short as possible
  toml,   // valid TOML: strings quoted, reals always look like reals
};

std::string format_value(const Value& value, Style style, std::size_t max_elements = 0) {
  const auto real = [style](double x) { return style == Style::toml ? format_toml_real(x) : format_number(x); };
  // Long lists in the listing show their ends and a count; the TOML text shows everything.
  const auto list = [max_elements](const auto& items, const auto& format_item) {
    const std::size_t n = items.size();
    const bool abbreviate = max_elements > 0 && n > max_elements;
    std::string text = "[";
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) text += ", ";
      if (abbreviate && i == max_elements - 1) {
        text += "... (" + std::to_string(n - max_elements) + " more), ";
        i = n - 1;
      }
      text += format_item(items[i]);
    }
    return text + "]";
  };
  return std::visit(
      [&](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          return real(v);
        } else if constexpr (std::is_same_v<T, long long>) {
          return std::to_string(v);
        } else if constexpr (std::is_same_v<T, bool>) {
          return v ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::string>) {
          return style == Style::toml ? quote_toml(v) : v;
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          return list(v, real);
        } else if constexpr (std::is_same_v<T, std::vector<std::array<double, 2>>>) {
          return list(v, [&](const std::array<double, 2>& p) { return "[" + real(p[0]) + ", " + real(p[1]) + "]"; });
        } else {
          return list(v, [](const std::string& s) { return quote_toml(s); });
        }
      },
      value);
}

// ---------------------------------------------------------------- schema consistency

void check_schema(const TableSpec& spec, const std::string& path) {
  const auto schema_error = [&](const std::string& what) {
    throw std::logic_error("case schema, table '" + (path.empty() ? std::string("(root)") : path) + "': " + what);
  };
  std::vector<std::string> names = declared_names(spec);
  for (const auto& name : names)
    if (!is_bare_key(name)) schema_error("name '" + name + "' must be a bare TOML key ([A-Za-z0-9_-]+)");
  std::sort(names.begin(), names.end());
  if (const auto dup = std::adjacent_find(names.begin(), names.end()); dup != names.end())
    schema_error("'" + *dup + "' is declared twice");
  for (const auto& key : spec.keys) {
    const bool numeric = key.kind == ValueKind::real || key.kind == ValueKind::integer ||
                         key.kind == ValueKind::real_list || key.kind == ValueKind::pair_list;
    const bool textual = key.kind == ValueKind::string || key.kind == ValueKind::string_list;
    if ((key.min || key.max) && !numeric) schema_error("key '" + key.name + "' has bounds but is not numeric");
    if (!key.choices.empty() && !textual) schema_error("key '" + key.name + "' has choices but is not a string");
    if (key.min && key.max && *key.min > *key.max) schema_error("key '" + key.name + "' has min > max");
    if (key.default_value) {
      Value converted;
      if (auto problem = convert(key, *key.default_value, converted))
        schema_error("default of key '" + key.name + problem->element + "' " + problem->message);
    }
  }
  for (const auto& table : spec.tables) check_schema(table, join_key(path, table.name));
  for (const auto& array : spec.table_arrays) check_schema(array, join_key(path, array.name));
}

// ---------------------------------------------------------------- reading and parsing

std::string read_case_text(const fs::path& file, const std::string& label) {
  const auto cannot_open = [&](const std::string& why) {
    return InputError("case file '" + label + "': cannot be opened (" + why + ")");
  };
  std::error_code ec;
  const auto status = fs::status(file, ec);
  if (!fs::exists(status)) throw cannot_open("no such file");
  if (fs::is_directory(status)) throw cannot_open("it is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw cannot_open("not readable");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw cannot_open("read error");
  return text.str();
}

// The line of the last " N | source" row of a toml11 message: its only row, or, when it
// shows a first definition and a conflicting one, the conflicting one.
unsigned last_quoted_line(const std::string& message) {
  std::istringstream rows(message);
  std::string row;
  unsigned quoted = 0;
  while (std::getline(rows, row)) {
    const auto digits = row.find_first_not_of(' ');
    if (digits == std::string::npos || !std::isdigit(static_cast<unsigned char>(row[digits]))) continue;
    unsigned line = 0;
    const auto [end, ec] = std::from_chars(row.data() + digits, row.data() + row.size(), line);
    if (ec == std::errc() && std::string_view(end, row.data() + row.size()).starts_with(" | ")) quoted = line;
  }
  return quoted;
}

// toml11 already points at the offending text; keep its picture under a "FILE:LINE:" summary.
std::string describe_syntax_error(const std::string& what, const std::string& label) {
  std::string summary = what.substr(0, what.find('\n'));
  if (summary.starts_with("[error]")) summary = trim(summary.substr(7));
  const std::string picture = what.find('\n') == std::string::npos ? "" : what.substr(what.find('\n'));
  const unsigned line = last_quoted_line(what);
  return label + (line > 0 ? ":" + std::to_string(line) : "") + ": invalid TOML: " + summary + picture;
}

toml::value parse_case_text(const std::string& text, const std::string& label) {
  std::istringstream in(text);
  try {
    return toml::parse(in, label);
  } catch (const toml::syntax_error& e) {
    throw InputError(describe_syntax_error(e.what(), label));
  } catch (const std::exception& e) {
    throw InputError(label + ": invalid TOML: " + e.what());
  }
}

// ---------------------------------------------------------------- overrides

struct KeySegment {
  std::string name;
  std::optional<std::size_t> index;  // gauge[1] or gauge.1
};

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::size_t parse_index(std::string_view digits) {
  std::size_t index = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
  return ec == std::errc() && end == digits.data() + digits.size() ? index : std::string::npos;
}

std::optional<std::vector<KeySegment>> split_override_key(std::string_view key) {
  std::vector<KeySegment> segments;
  std::size_t start = 0;
  while (start <= key.size()) {
    const std::size_t dot = std::min(key.find('.', start), key.size());
    std::string_view part = key.substr(start, dot - start);
    start = dot + 1;
    if (all_digits(part)) {
      if (segments.empty() || segments.back().index) return std::nullopt;
      segments.back().index = parse_index(part);
      continue;
    }
    KeySegment segment;
    if (const auto open = part.find('['); open != std::string_view::npos) {
      if (!part.ends_with(']') || !all_digits(part.substr(open + 1, part.size() - open - 2))) return std::nullopt;
      segment.index = parse_index(part.substr(open + 1, part.size() - open - 2));
      part = part.substr(0, open);
    }
    if (!is_bare_key(part)) return std::nullopt;
    segment.name = std::string(part);
    segments.push_back(std::move(segment));
  }
  for (const auto& segment : segments)
    if (segment.index == std::string::npos) return std::nullopt;
  return segments;
}

// ---------------------------------------------------------------- the loader

class Loader {
 public:
  Loader(std::string label, const TableSpec& schema) : label_(std::move(label)), schema_(schema) {}

  void apply_override(toml::value& doc, const std::string& text);
  ResolvedTable resolve(const TableSpec& spec, const toml::value* given, std::string path,
                        std::string header, unsigned line) const;

 private:
  unsigned line_of(const toml::value& v) const {
    const auto location = v.location();
    return location.file_name() == label_ ? location.line() : 0;
  }
  std::string at(unsigned line) const { return line > 0 ? label_ + ":" + std::to_string(line) : label_; }
  std::string expected_clause(const TableSpec& spec, const std::string& name) const;
  void check_unknown_keys(const TableSpec& spec, const toml::value& table, const std::string& path) const;
  toml::value parse_override_value(const KeySpec& spec, const std::string& raw, const std::string& full_key,
                                   const std::string& text) const;
  ResolvedKey resolve_key(const KeySpec& spec, const toml::value* given, const std::string& path,
                          unsigned table_line) const;

  std::string label_;
  const TableSpec& schema_;
  std::map<std::string, std::string> set_texts_;  // full key -> the --set argument that set it
};

std::string Loader::expected_clause(const TableSpec& spec, const std::string& name) const {
  const std::vector<std::string> names = declared_names(spec);
  std::string clause = names.empty() ? " (this table takes no keys)" : " (expected one of: " + join(names, ", ") + ")";
  if (const auto near = closest(name, names); !near.empty()) {
    clause += "; did you mean '" + near + "'?";
  } else {
    std::vector<std::string> homes;
    tables_declaring(schema_, "", false, name, homes);
    if (!homes.empty()) clause += "; '" + name + "' is a key of " + join(homes, ", ");
  }
  return clause;
}

void Loader::check_unknown_keys(const TableSpec& spec, const toml::value& table, const std::string& path) const {
  // Report the earliest unknown key in the file, so the message is stable and useful.
  const std::string* first_name = nullptr;
  unsigned first_line = 0;
  for (const auto& [name, value] : table.as_table()) {
    if (declares(spec, name)) continue;
    const unsigned line = line_of(value);
    const auto order = [](unsigned l) { return l == 0 ? ~0u : l; };
    if (!first_name || order(line) < order(first_line) || (line == first_line && name < *first_name)) {
      first_name = &name;
      first_line = line;
    }
  }
  if (first_name)
    throw InputError(at(first_line) + ": unknown key '" + join_key(path, *first_name) + "'" +
                     expected_clause(spec, *first_name));
}

toml::value Loader::parse_override_value(const KeySpec& spec, const std::string& raw, const std::string& full_key,
                                         const std::string& text) const {
  // A string key takes an unquoted value literally: --set case.name=dam break.
  const bool quoted = raw.starts_with('"') || raw.starts_with('\'');
  if (spec.kind == ValueKind::string && !quoted) return toml::value(raw);
  try {
    std::istringstream in("value = " + raw + "\n");
    const toml::value parsed = toml::parse(in, "--set");
    if (parsed.as_table().size() == 1 && parsed.contains("value")) return parsed.at("value");
  } catch (const std::exception&) {
    // Falls through to the message below, which says what the key expects.
  }
  throw InputError("--set " + text + ": key '" + full_key + "' must be " + describe_kind(spec) + ", got '" + raw +
                   "', which is not a TOML value");
}

void Loader::apply_override(toml::value& doc, const std::string& text) {
  const auto fail = [&](const std::string& what) -> InputError { return InputError("--set " + text + ": " + what); };
  const auto equals = text.find('=');
  if (equals == std::string::npos) throw fail("expected KEY=VALUE, e.g. --set time.end=30");
  const std::string key = trim(std::string_view(text).substr(0, equals));
  const std::string raw = trim(std::string_view(text).substr(equals + 1));
  const auto segments = split_override_key(key);
  if (key.empty() || !segments) throw fail("malformed key '" + key + "' (expected a.b.c or gauge[1].x)");

  const TableSpec* spec = &schema_;
  toml::value* node = &doc;  // always a table
  std::string path;
  for (std::size_t i = 0; i < segments->size(); ++i) {
    const KeySegment& segment = (*segments)[i];
    const bool last = i + 1 == segments->size();
    const std::string full = join_key(path, segment.name);
    auto& members = node->as_table();
    const auto existing = members.find(segment.name);
    const auto wrong_type = [&](const std::string& expected) {
      const toml::value& v = existing->second;
      return InputError(at(line_of(v)) + ": key '" + full + "' must be " + expected + ", got " + type_phrase(v));
    };

    if (const KeySpec* key_spec = find_named(spec->keys, segment.name)) {
      if (segment.index || !last)
        throw fail("'" + full + "' is " + describe_kind(*key_spec) + ", not a table or an array of tables");
      members[segment.name] = parse_override_value(*key_spec, raw, full, text);
      set_texts_[full] = text;
      return;
    }
    if (const TableSpec* table = find_named(spec->tables, segment.name)) {
      if (segment.index) throw fail("'" + full + "' is a table, not an array of tables");
      if (last) throw fail("'" + full + "' is a table; set one of its keys, e.g. " + full + ".KEY=VALUE");
      if (existing == members.end()) {
        node = &(members[segment.name] = toml::value(toml::table{}));
      } else {
        if (!existing->second.is_table()) throw wrong_type("a table");
        node = &existing->second;
      }
      spec = table;
      path = full;
      continue;
    }
    if (const TableSpec* array = find_named(spec->table_arrays, segment.name)) {
      if (!segment.index)
        throw fail("'" + full + "' is an array of tables; address one element, e.g. " + full + "[0].KEY=VALUE");
      const std::string element = full + element_index(*segment.index);
      if (last) throw fail("'" + element + "' is a table; set one of its keys, e.g. " + element + ".KEY=VALUE");
      if (existing != members.end() && !existing->second.is_array()) throw wrong_type("an array of tables");
      const std::size_t count = existing == members.end() ? 0 : existing->second.as_array().size();
      if (*segment.index >= count)
        throw fail("there is no " + element + "; the case file has " + std::to_string(count) + " [[" + full +
                   "]] entr" + (count == 1 ? "y" : "ies") + ", numbered from 0");
      toml::value& item = existing->second.as_array()[*segment.index];
      if (!item.is_table())
        throw InputError(at(line_of(item)) + ": key '" + element + "' must be a table, got " + type_phrase(item));
      node = &item;
      spec = array;
      path = element;
      continue;
    }
    throw fail("unknown key '" + full + "'" + expected_clause(*spec, segment.name));
  }
}

ResolvedKey Loader::resolve_key(const KeySpec& spec, const toml::value* given, const std::string& path,
                                unsigned table_line) const {
  const std::string full = join_key(path, spec.name);
  ResolvedKey resolved;
  resolved.spec = &spec;
  if (!given) {
    if (!spec.default_value)
      throw InputError(at(table_line) + ": missing required key '" + full + "' " + summarise_key(spec));
    convert(spec, *spec.default_value, resolved.value);  // cannot fail: check_schema converted it already
    return resolved;
  }
  if (const auto set = set_texts_.find(full); set != set_texts_.end()) {
    resolved.origin = Origin::set;
    resolved.set_text = set->second;
  } else {
    resolved.origin = Origin::file;
    resolved.line = line_of(*given);
  }
  if (auto problem = convert(spec, *given, resolved.value)) {
    const std::string where = resolved.origin == Origin::set ? "--set " + resolved.set_text : at(resolved.line);
    throw InputError(where + ": key '" + full + problem->element + "' " + problem->message);
  }
  return resolved;
}

ResolvedTable Loader::resolve(const TableSpec& spec, const toml::value* given, std::string path,
                              std::string header, unsigned line) const {
  ResolvedTable out;
  out.spec = &spec;
  out.present = given != nullptr;
  out.line = line;
  if (given) check_unknown_keys(spec, *given, path);
  const auto member = [given](const std::string& name) -> const toml::value* {
    if (!given) return nullptr;
    const auto& members = given->as_table();
    const auto found = members.find(name);
    return found == members.end() ? nullptr : &found->second;
  };

  for (const auto& key : spec.keys) out.keys.push_back(resolve_key(key, member(key.name), path, line));

  for (const auto& table : spec.tables) {
    const std::string full = join_key(path, table.name);
    const std::string table_header = join_key(header, table.name);
    const toml::value* v = member(table.name);
    if (v && !v->is_table())
      throw InputError(at(line_of(*v)) + ": key '" + full + "' must be a table [" + table_header + "], got " +
                       type_phrase(*v));
    if (!v && table.required)
      throw InputError(at(line) + ": missing required table [" + table_header + "] (" + table.description + ")");
    out.tables.push_back(resolve(table, v, full, table_header, v ? line_of(*v) : 0));
  }

  for (const auto& array : spec.table_arrays) {
    const std::string full = join_key(path, array.name);
    const std::string array_header = join_key(header, array.name);
    auto& elements = out.arrays.emplace_back();
    const toml::value* v = member(array.name);
    if (!v) continue;
    if (!v->is_array())
      throw InputError(at(line_of(*v)) + ": key '" + full + "' must be an array of tables [[" + array_header +
                       "]], got " + type_phrase(*v));
    const auto& items = v->as_array();
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string element = full + element_index(i);
      if (!items[i].is_table())
        throw InputError(at(line_of(items[i])) + ": key '" + element + "' must be a table, got " +
                         type_phrase(items[i]));
      elements.push_back(resolve(array, &items[i], element, array_header, line_of(items[i])));
    }
  }
  out.path = std::move(path);
  out.toml_header = std::move(header);
  return out;
}

// ---------------------------------------------------------------- Params helpers

const char* value_kind_article(ValueKind kind) {
  return kind == ValueKind::integer ? "an" : "a";
}

const ResolvedKey& key_entry(const ResolvedTable& table, std::string_view key, const char* accessor) {
  const KeySpec* spec = find_named(table.spec->keys, key);
  if (!spec)
    throw std::logic_error(std::string("Params::") + accessor + ": '" + join_key(table.path, key) +
                           "' is not a key declared in the case schema");
  return table.keys[index_of(table.spec->keys, spec)];
}

template <class T>
const T& typed_value(const ResolvedTable& table, std::string_view key, ValueKind kind, const char* accessor) {
  const ResolvedKey& entry = key_entry(table, key, accessor);
  if (entry.spec->kind != kind)
    throw std::logic_error(std::string("Params::") + accessor + ": '" + join_key(table.path, key) +
                           "' is declared as " +
                           value_kind_article(entry.spec->kind) + " " + kind_name(entry.spec->kind) + ", not " +
                           value_kind_article(kind) + " " + kind_name(kind));
  return std::get<T>(entry.value);
}

std::string table_where(const ResolvedCase& loaded, const ResolvedTable& table) {
  return table.line > 0 ? loaded.label + ":" + std::to_string(table.line) : loaded.label;
}

std::string key_where(const ResolvedCase& loaded, const ResolvedTable& table, const ResolvedKey& key) {
  switch (key.origin) {
    case Origin::set: return "--set " + key.set_text;
    case Origin::file:
      if (key.line > 0) return loaded.label + ":" + std::to_string(key.line);
      break;
    case Origin::default_value: break;
  }
  return table_where(loaded, table);
}

// Visits every table depth-first in schema order: keys of a table before its sub-tables,
// sub-tables before arrays of tables — the order TOML needs when writing it back.
template <class Visit>
void for_each_table(const ResolvedTable& table, const Visit& visit, bool is_array_element = false) {
  visit(table, is_array_element);
  for (const auto& sub : table.tables) for_each_table(sub, visit, false);
  for (const auto& elements : table.arrays)
    for (const auto& element : elements) for_each_table(element, visit, true);
}

}  // namespace

// ---------------------------------------------------------------- Params

const detail::ResolvedTable& Params::resolved() const {
  if (!table_) throw std::logic_error("Params: empty view (not obtained from load_case)");
  return *table_;
}

double Params::real(std::string_view key) const {
  return typed_value<double>(resolved(), key, ValueKind::real, "real");
}

long long Params::integer(std::string_view key) const {
  return typed_value<long long>(resolved(), key, ValueKind::integer, "integer");
}

bool Params::boolean(std::string_view key) const {
  return typed_value<bool>(resolved(), key, ValueKind::boolean, "boolean");
}

const std::string& Params::string(std::string_view key) const {
  return typed_value<std::string>(resolved(), key, ValueKind::string, "string");
}

std::vector<double> Params::reals(std::string_view key) const {
  return typed_value<std::vector<double>>(resolved(), key, ValueKind::real_list, "reals");
}

std::vector<std::array<double, 2>> Params::pairs(std::string_view key) const {
  return typed_value<std::vector<std::array<double, 2>>>(resolved(), key, ValueKind::pair_list, "pairs");
}

std::vector<std::string> Params::strings(std::string_view key) const {
  return typed_value<std::vector<std::string>>(resolved(), key, ValueKind::string_list, "strings");
}

bool Params::has_table(std::string_view name) const {
  const ResolvedTable& t = resolved();
  const TableSpec* spec = find_named(t.spec->tables, name);
  if (!spec)
    throw std::logic_error("Params::has_table: '" + join_key(t.path, name) +
                           "' is not a table declared in the case schema");
  return t.tables[index_of(t.spec->tables, spec)].present;
}

Params Params::table(std::string_view name) const {
  const ResolvedTable& t = resolved();
  const TableSpec* spec = find_named(t.spec->tables, name);
  if (!spec)
    throw std::logic_error("Params::table: '" + join_key(t.path, name) +
                           "' is not a table declared in the case schema");
  return Params(case_, &t.tables[index_of(t.spec->tables, spec)]);
}

std::vector<Params> Params::table_array(std::string_view name) const {
  const ResolvedTable& t = resolved();
  const TableSpec* spec = find_named(t.spec->table_arrays, name);
  if (!spec)
    throw std::logic_error("Params::table_array: '" + join_key(t.path, name) +
                           "' is not an array of tables declared in the case schema");
  std::vector<Params> elements;
  for (const auto& element : t.arrays[index_of(t.spec->table_arrays, spec)])
    elements.push_back(Params(case_, &element));
  return elements;
}

bool Params::was_given(std::string_view key) const {
  return key_entry(resolved(), key, "was_given").origin != Origin::default_value;
}

std::filesystem::path Params::existing_file(std::string_view key) const {
  const std::string& written = typed_value<std::string>(resolved(), key, ValueKind::string, "existing_file");
  if (written.empty()) fail(key, "is empty; a file name is required");
  fs::path file(written);
  if (file.is_relative()) file = case_->file.parent_path() / file;
  file = file.lexically_normal();
  const std::string shown = "'" + written + "'" + (file.string() == written ? "" : " (" + file.string() + ")");
  std::error_code ec;
  const auto status = fs::status(file, ec);
  if (!fs::exists(status)) fail(key, "file " + shown + " does not exist");
  if (fs::is_directory(status)) fail(key, shown + " is a directory, not a file");
  return file;
}

void Params::fail(std::string_view key, const std::string& what) const {
  const ResolvedTable& t = resolved();
  if (key.empty()) {
    const std::string table = t.path.empty() ? "" : "table '" + t.path + "': ";
    throw InputError(table_where(*case_, t) + ": " + table + what);
  }
  const ResolvedKey& entry = key_entry(t, key, "fail");
  throw InputError(key_where(*case_, t, entry) + ": key '" + join_key(t.path, key) + "': " + what);
}

std::string Params::path() const { return resolved().path; }

// ---------------------------------------------------------------- CaseFile

std::string CaseFile::resolved_listing() const {
  struct Row {
    std::string text;  // "time.end = 20.0", or a group header
    std::string units;
    std::string origin;
    bool header = false;
  };
  constexpr std::size_t max_list_elements = 6;
  std::vector<Row> rows;
  for_each_table(root.resolved(), [&](const ResolvedTable& table, bool) {
    if (table.keys.empty()) return;
    if (!table.path.empty()) rows.push_back({"[" + table.path + "]", "", "", true});
    for (const auto& key : table.keys) {
      std::string origin = key.origin == Origin::default_value ? "(default)"
                           : key.origin == Origin::set         ? "(--set)"
                                                               : "(file line " + std::to_string(key.line) + ")";
      rows.push_back({join_key(table.path, key.spec->name) + " = " +
                          format_value(key.value, Style::toml, max_list_elements),
                      key.spec->units.empty() ? "" : "[" + key.spec->units + "]", std::move(origin), false});
    }
  });
  // Align the units and origin columns; very long values just push their own row out.
  std::size_t text_width = 0, units_width = 0;
  for (const auto& row : rows) {
    if (row.header) continue;
    text_width = std::max(text_width, std::min<std::size_t>(row.text.size(), 56));
    units_width = std::max(units_width, row.units.size());
  }
  std::string listing;
  for (const auto& row : rows) {
    if (row.header) {
      listing += row.text + "\n";
      continue;
    }
    std::string line = row.text;
    line.resize(std::max(line.size(), text_width), ' ');
    std::string units = row.units;
    units.resize(units_width, ' ');
    line += "  " + units + "  " + row.origin;
    listing += line + "\n";
  }
  return listing;
}

std::vector<std::pair<std::string, std::string>> CaseFile::resolved_key_values() const {
  std::vector<std::pair<std::string, std::string>> values;
  for_each_table(root.resolved(), [&](const ResolvedTable& table, bool) {
    for (const auto& key : table.keys)
      values.emplace_back(join_key(table.path, key.spec->name), format_value(key.value, Style::plain));
  });
  return values;
}

std::string CaseFile::resolved_toml() const {
  const ResolvedTable& top = root.resolved();  // throws on an empty CaseFile before case_ is used
  std::string text = "# Resolved parameters of '" + root.case_->label + "', defaults included.\n";
  for_each_table(top, [&](const ResolvedTable& table, bool is_array_element) {
    if (!table.toml_header.empty())
      text += is_array_element ? "\n[[" + table.toml_header + "]]\n" : "\n[" + table.toml_header + "]\n";
    for (const auto& key : table.keys) text += key.spec->name + " = " + format_value(key.value, Style::toml) + "\n";
  });
  return text;
}

CaseFile load_case(const std::filesystem::path& file, const TableSpec& schema,
                   const std::vector<std::string>& overrides) {
  check_schema(schema, "");
  auto loaded = std::make_shared<ResolvedCase>();
  loaded->file = file;
  loaded->label = file.string();
  loaded->schema = schema;
  toml::value doc = parse_case_text(read_case_text(file, loaded->label), loaded->label);
  Loader loader(loaded->label, loaded->schema);
  for (const auto& text : overrides) loader.apply_override(doc, text);
  loaded->root = loader.resolve(loaded->schema, &doc, "", "", 0);

  const ResolvedTable* root_table = &loaded->root;
  return CaseFile{file, Params(std::move(loaded), root_table)};
}

// ---------------------------------------------------------------- Markdown reference

namespace {

std::string markdown_cell(std::string text) {
  std::string escaped;
  for (const char c : text) {
    if (c == '|') escaped += '\\';
    escaped += c;
  }
  return escaped;
}

std::string range_text(const KeySpec& key) {
  std::string text;
  if (key.min && key.max) {
    text = std::string(key.min_exclusive ? "(" : "[") + format_number(*key.min) + ", " + format_number(*key.max) +
           (key.max_exclusive ? ")" : "]");
  } else if (key.min) {
    text = bound_text(key.min_exclusive, true, *key.min);
  } else if (key.max) {
    text = bound_text(key.max_exclusive, false, *key.max);
  }
  const bool list = key.kind == ValueKind::real_list || key.kind == ValueKind::pair_list ||
                    key.kind == ValueKind::string_list;
  if (!key.choices.empty()) {
    std::vector<std::string> choices;
    for (const auto& choice : key.choices) choices.push_back("`" + choice + "`");
    text = join(choices, ", ");
  }
  return list && !text.empty() ? "each: " + text : text;
}

void reference_section(const TableSpec& spec, const std::string& header, bool is_array, std::string& out) {
  if (!header.empty()) {
    out += "\n## `" + std::string(is_array ? "[[" : "[") + header + (is_array ? "]]" : "]") + "`\n\n";
    if (!spec.description.empty()) out += spec.description + "\n\n";
    if (is_array)
      out += "Array of tables: repeat the section once per element; absent means none.\n\n";
    else if (spec.required)
      out += "Required.\n\n";
    else
      out += "Optional; when absent, its keys take their defaults.\n\n";
  } else if (!spec.keys.empty()) {
    out += "\n## Top-level keys\n\n";
  }
  if (!spec.keys.empty()) {
    out += "| key | type | units | default | range/choices | description |\n";
    out += "|---|---|---|---|---|---|\n";
    for (const auto& key : spec.keys) {
      std::string default_text = "required";
      if (key.default_value) {
        detail::Value value;
        convert(key, *key.default_value, value);
        default_text = "`" + format_value(value, Style::toml) + "`";
      }
      out += "| `" + key.name + "` | " + kind_name(key.kind) + " | " + markdown_cell(key.units) + " | " +
             markdown_cell(default_text) + " | " + markdown_cell(range_text(key)) + " | " +
             markdown_cell(key.description) + " |\n";
    }
  }
  for (const auto& table : spec.tables) reference_section(table, join_key(header, table.name), false, out);
  for (const auto& array : spec.table_arrays) reference_section(array, join_key(header, array.name), true, out);
}

}  // namespace

std::string schema_reference_markdown(const TableSpec& schema) {
  check_schema(schema, "");
  std::string out = "# Case file reference\n";
  if (!schema.description.empty()) out += "\n" + schema.description + "\n";
  reference_section(schema, "", false, out);
  return out;
}

}  // namespace sphswe::io

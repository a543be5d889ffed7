#include "sphswe/io/case_schema.hpp"

#include <utility>

namespace sphswe::io {

KeySpec& KeySpec::range(double lo, double hi) {
  return at_least(lo).at_most(hi);
}

KeySpec& KeySpec::at_least(double lo) {
  min = lo;
  min_exclusive = false;
  return *this;
}

KeySpec& KeySpec::at_most(double hi) {
  max = hi;
  max_exclusive = false;
  return *this;
}

KeySpec& KeySpec::above(double lo) {
  min = lo;
  min_exclusive = true;
  return *this;
}

KeySpec& KeySpec::below(double hi) {
  max = hi;
  max_exclusive = true;
  return *this;
}

KeySpec& KeySpec::one_of(std::vector<std::string> allowed) {
  choices = std::move(allowed);
  return *this;
}

namespace {

KeySpec make_key(std::string name, ValueKind kind, std::string units, std::string description,
                 std::optional<toml::value> default_value = std::nullopt) {
  KeySpec key;
  key.name = std::move(name);
  key.kind = kind;
  key.units = std::move(units);
  key.description = std::move(description);
  key.default_value = std::move(default_value);
  return key;
}

}  // namespace

KeySpec real_key(std::string name, std::string units, std::string description) {
  return make_key(std::move(name), ValueKind::real, std::move(units), std::move(description));
}

KeySpec real_key(std::string name, std::string units, std::string description, double default_value) {
  return make_key(std::move(name), ValueKind::real, std::move(units), std::move(description),
                  toml::value(default_value));
}

KeySpec integer_key(std::string name, std::string units, std::string description) {
  return make_key(std::move(name), ValueKind::integer, std::move(units), std::move(description));
}

KeySpec integer_key(std::string name, std::string units, std::string description,
                    long long default_value) {
  return make_key(std::move(name), ValueKind::integer, std::move(units), std::move(description),
                  toml::value(static_cast<toml::integer>(default_value)));
}

KeySpec bool_key(std::string name, std::string description) {
  return make_key(std::move(name), ValueKind::boolean, "", std::move(description));
}

KeySpec bool_key(std::string name, std::string description, bool default_value) {
  return make_key(std::move(name), ValueKind::boolean, "", std::move(description),
                  toml::value(default_value));
}

KeySpec string_key(std::string name, std::string description) {
  return make_key(std::move(name), ValueKind::string, "", std::move(description));
}

KeySpec string_key(std::string name, std::string description, std::string default_value) {
  return make_key(std::move(name), ValueKind::string, "", std::move(description),
                  toml::value(std::move(default_value)));
}

KeySpec real_list_key(std::string name, std::string units, std::string description) {
  return make_key(std::move(name), ValueKind::real_list, std::move(units), std::move(description));
}

KeySpec real_list_key(std::string name, std::string units, std::string description,
                      std::vector<double> default_value) {
  toml::array values;
  for (double x : default_value) values.emplace_back(x);
  return make_key(std::move(name), ValueKind::real_list, std::move(units), std::move(description),
                  toml::value(std::move(values)));
}

KeySpec pair_list_key(std::string name, std::string units, std::string description) {
  return make_key(std::move(name), ValueKind::pair_list, std::move(units), std::move(description));
}

KeySpec pair_list_key(std::string name, std::string units, std::string description,
                      std::vector<std::array<double, 2>> default_value) {
  toml::array pairs;
  for (const auto& [a, b] : default_value) pairs.emplace_back(toml::array{toml::value(a), toml::value(b)});
  return make_key(std::move(name), ValueKind::pair_list, std::move(units), std::move(description),
                  toml::value(std::move(pairs)));
}

KeySpec string_list_key(std::string name, std::string description) {
  return make_key(std::move(name), ValueKind::string_list, "", std::move(description));
}

KeySpec string_list_key(std::string name, std::string description,
                        std::vector<std::string> default_value) {
  toml::array strings;
  for (auto& s : default_value) strings.emplace_back(std::move(s));
  return make_key(std::move(name), ValueKind::string_list, "", std::move(description),
                  toml::value(std::move(strings)));
}

const char* kind_name(ValueKind kind) {
  switch (kind) {
    case ValueKind::real: return "real";
    case ValueKind::integer: return "integer";
    case ValueKind::boolean: return "boolean";
    case ValueKind::string: return "string";
    case ValueKind::real_list: return "list of reals";
    case ValueKind::pair_list: return "list of pairs";
    case ValueKind::string_list: return "list of strings";
  }
  return "?";
}

}  // namespace sphswe::io

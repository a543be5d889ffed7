#pragma once
// Shell helpers for the tests that drive the CLI binary.
#include <string>

namespace sphswe::testing {

/// Single-quotes a string for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string quoted = "'";
  for (const char c : s) {
    if (c == '\'') quoted.append("'\\''");
    else quoted.push_back(c);
  }
  quoted.push_back('\'');
  return quoted;
}

}  // namespace sphswe::testing

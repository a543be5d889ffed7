#pragma once
// Error kinds that map to the CLI's exit codes (README, "Exit codes").
#include <cstdio>
#include <stdexcept>
#include <string>

namespace sphswe {

/// Bad input (case file, command line, data file): exit code 2.
/// The message names the file, the line, the key and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A numerical failure (NaN, negative depth, time-step collapse): exit code 3.
/// The message names the particle, its place and the simulated time.
class NumericalFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A number as error messages show it: up to 10 significant digits, no trailing zeros.
inline std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

}  // namespace sphswe

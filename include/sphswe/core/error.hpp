#pragma once
// Error kinds that map to the CLI's exit codes (README, "Exit codes").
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

}  // namespace sphswe

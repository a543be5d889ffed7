#pragma once
// Reads a probe or reference CSV (one header line, '#' comment lines) into its numeric columns.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace sphswe::testing {

inline std::vector<std::vector<double>> read_csv_columns(const std::filesystem::path& file) {
  std::ifstream in(file);
  REQUIRE_MESSAGE(in, "cannot read " << file.string());
  std::vector<std::vector<double>> columns;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream row(line);
    std::string cell;
    for (std::size_t c = 0; std::getline(row, cell, ','); ++c) {
      if (columns.size() <= c) columns.emplace_back();
      // strtod, not stod: a subnormal value (a velocity of 1e-316 at rest) is a number, not an error.
      char* end = nullptr;
      const double value = std::strtod(cell.c_str(), &end);
      REQUIRE_MESSAGE(end != cell.c_str(), "not a number in " << file.string() << ": '" << cell << "'");
      columns[c].push_back(value);
    }
  }
  return columns;
}

}  // namespace sphswe::testing

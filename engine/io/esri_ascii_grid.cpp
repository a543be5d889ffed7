#include "sphswe/io/esri_ascii_grid.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "sphswe/core/error.hpp"

namespace sphswe::io {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// Whole token as a double (from_chars: locale-independent); a leading '+' is allowed.
std::optional<real> parse_real(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  real value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

constexpr const char* key_list = "ncols, nrows, xllcorner or xllcenter, yllcorner or yllcenter, cellsize, NODATA_value";

struct HeaderValue {
  real value;
  std::size_t line;
  std::string key;  // as written in the file
};

}  // namespace

EsriAsciiGrid read_esri_ascii_grid(const std::filesystem::path& file) {
  const std::string name = file.string();
  const auto at = [&](std::size_t line) { return name + ":" + std::to_string(line) + ": ESRI ASCII grid: "; };
  std::ifstream in(file);
  if (!in) throw InputError("ESRI ASCII grid '" + name + "': cannot be opened");

  // Header: "key value" lines until the first line that starts with a number.
  std::map<std::string, HeaderValue> header;  // keyed by canonical name: ncols, nrows, x, y, cellsize, nodata
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> first_data;
  while (std::getline(in, line)) {
    ++line_no;
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (parse_real(t[0]) || std::isdigit((unsigned char)t[0][0]) || t[0][0] == '-' || t[0][0] == '.') {
      first_data = t;
      break;
    }
    const std::string key = lower(t[0]);
    std::string canonical;
    if (key == "ncols" || key == "nrows" || key == "cellsize") canonical = key;
    else if (key == "xllcorner" || key == "xllcenter") canonical = "x";
    else if (key == "yllcorner" || key == "yllcenter") canonical = "y";
    else if (key == "nodata_value") canonical = "nodata";
    else
      throw InputError(at(line_no) + "unknown header key '" + t[0] + "' (expected one of " + key_list +
                       ", or the first row of values)");
    if (const auto it = header.find(canonical); it != header.end())
      throw InputError(at(line_no) + "header key '" + t[0] + "' repeats '" + it->second.key + "' given on line " +
                       std::to_string(it->second.line) + " (each header key may appear once)");
    if (t.size() != 2)
      throw InputError(at(line_no) + "expected exactly one number after header key '" + t[0] + "', got " +
                       std::to_string(t.size() - 1) + " fields");
    const auto value = parse_real(t[1]);
    if (!value || !std::isfinite(*value))
      throw InputError(at(line_no) + "header key '" + t[0] + "': expected a finite number, got '" + t[1] + "'");
    header[canonical] = {*value, line_no, t[0]};
  }
  const std::size_t data_line = line_no;  // the first row of values, or the last line
  for (const char* required : {"ncols", "nrows", "x", "y", "cellsize"})
    if (!header.count(required)) {
      const std::string what = std::string(required) == "x"   ? "xllcorner or xllcenter"
                               : std::string(required) == "y" ? "yllcorner or yllcenter"
                                                              : required;
      throw InputError(at(data_line) + "missing header key '" + what + "' before the " +
                       (first_data.empty() ? "end of the file" : "first row of values") +
                       " (the header needs ncols, nrows, xllcorner or xllcenter, yllcorner or yllcenter and "
                       "cellsize; NODATA_value is optional)");
    }

  EsriAsciiGrid g;
  for (const char* key : {"ncols", "nrows"}) {
    const HeaderValue& h = header.at(key);
    if (!(h.value >= 1 && h.value == std::floor(h.value) && h.value < 1e9))
      throw InputError(at(h.line) + "'" + h.key + "' must be a positive whole number, got " + number_text(h.value));
  }
  g.ncols = std::size_t(header.at("ncols").value);
  g.nrows = std::size_t(header.at("nrows").value);
  const HeaderValue& cell = header.at("cellsize");
  if (!(cell.value > 0)) throw InputError(at(cell.line) + "'" + cell.key + "' must be > 0, got " + number_text(cell.value));
  g.cellsize = cell.value;
  const HeaderValue& x = header.at("x");
  const HeaderValue& y = header.at("y");
  // Corner keys give the outer corner of the south-west cell; its centre is half a cell in.
  g.x_centre0 = x.value + (lower(x.key) == "xllcorner" ? g.cellsize / 2 : 0);
  g.y_centre0 = y.value + (lower(y.key) == "yllcorner" ? g.cellsize / 2 : 0);
  if (header.count("nodata")) g.nodata = header.at("nodata").value;

  // Values: a stream of numbers, normally one row per line (rows counted from 1 at the top).
  const std::size_t expected = g.ncols * g.nrows;
  std::vector<real> file_order;
  file_order.reserve(expected);
  struct LineCount {
    std::size_t line, count;
  };
  std::vector<LineCount> lines;
  const auto take = [&](const std::vector<std::string>& t, std::size_t no) {
    for (const std::string& token : t) {
      const std::size_t k = file_order.size();
      const auto value = parse_real(token);
      if (!value || !std::isfinite(*value))
        throw InputError(at(no) + "expected a finite number (row " + std::to_string(k / g.ncols + 1) + ", column " +
                         std::to_string(k % g.ncols + 1) + "), got '" + token + "'");
      file_order.push_back(*value);
    }
    lines.push_back({no, t.size()});
  };
  if (!first_data.empty()) take(first_data, line_no);
  while (std::getline(in, line)) {
    ++line_no;
    const auto t = tokens(line);
    if (!t.empty()) take(t, line_no);
  }

  if (file_order.size() != expected) {
    const std::string totals = " (" + std::to_string(file_order.size()) + " values in all, expected nrows x ncols = " +
                               std::to_string(g.nrows) + " x " + std::to_string(g.ncols) + " = " +
                               std::to_string(expected) + ")";
    // One row per line: name the first line that does not hold a full row.
    for (std::size_t r = 0; r < lines.size(); ++r)
      if (lines[r].count != g.ncols) {
        const std::string rows = r < g.nrows ? "row " + std::to_string(r + 1) : "line after the last row";
        throw InputError(at(lines[r].line) + rows + " has " + std::to_string(lines[r].count) + " values, expected ncols = " +
                         std::to_string(g.ncols) + totals);
      }
    if (lines.size() < g.nrows)
      throw InputError(at(line_no) + "the file ends after row " + std::to_string(lines.size()) + ", expected nrows = " +
                       std::to_string(g.nrows) + " rows; row " + std::to_string(lines.size() + 1) + " is missing" + totals);
    throw InputError(at(lines[g.nrows].line) + "row " + std::to_string(g.nrows + 1) + " is beyond nrows = " +
                     std::to_string(g.nrows) + totals);
  }

  g.values.resize(expected);
  for (std::size_t r = 0; r < g.nrows; ++r)
    std::copy_n(file_order.begin() + std::ptrdiff_t(r * g.ncols), g.ncols,
                g.values.begin() + std::ptrdiff_t((g.nrows - 1 - r) * g.ncols));
  return g;
}

namespace {

// Cell of the interpolant along one axis: lower index i and fraction f in [0, 1]; `inside` is
// false where the coordinate is clamped (outside the first and last centres).
struct Axis {
  std::size_t i;
  real f;
  bool inside;
};
Axis locate(real coordinate, real centre0, real h, std::size_t n) {
  const real u = (coordinate - centre0) / h;
  if (n == 1) return {0, 0, false};
  const real last = real(n - 1);
  if (u < 0) return {0, 0, false};
  if (u > last) return {n - 2, 1, false};
  const auto i = std::min(std::size_t(u), n - 2);
  return {i, u - real(i), true};
}

}  // namespace

real EsriAsciiGrid::bilinear(real x, real y) const {
  if (!std::isfinite(x) || !std::isfinite(y))
    throw InputError("ESRI ASCII grid: bilinear interpolation at a non-finite point (" + number_text(x) + ", " + number_text(y) + ")");
  const Axis ax = locate(x, x_centre0, cellsize, ncols), ay = locate(y, y_centre0, cellsize, nrows);
  real sum = 0;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      const real w = (di ? ax.f : 1 - ax.f) * (dj ? ay.f : 1 - ay.f);
      if (w == 0) continue;
      const real z = at(ax.i + di, ay.i + dj);
      if (nodata && z == *nodata)
        throw InputError("ESRI ASCII grid: bilinear interpolation at (" + number_text(x) + ", " + number_text(y) +
                         ") needs the nodata cell at column " + std::to_string(ax.i + di) + ", row " +
                         std::to_string(ay.i + dj) + " (0-based from the south-west)");
      sum += w * z;
    }
  return sum;
}

std::array<real, 2> EsriAsciiGrid::gradient(real x, real y) const {
  if (!std::isfinite(x) || !std::isfinite(y))
    throw InputError("ESRI ASCII grid: gradient at a non-finite point (" + number_text(x) + ", " + number_text(y) + ")");
  const Axis ax = locate(x, x_centre0, cellsize, ncols), ay = locate(y, y_centre0, cellsize, nrows);
  const auto z = [&](std::size_t i, std::size_t j) {
    const real v = at(i, j);
    if (nodata && v == *nodata)
      throw InputError("ESRI ASCII grid: gradient at (" + number_text(x) + ", " + number_text(y) + ") needs the nodata cell at column " +
                       std::to_string(i) + ", row " + std::to_string(j) + " (0-based from the south-west)");
    return v;
  };
  // Differences along one axis, blended along the other (weights exactly 0 skip their row).
  std::array<real, 2> g{0, 0};
  if (ax.inside)
    for (int dj = 0; dj < 2; ++dj) {
      const real w = dj ? ay.f : 1 - ay.f;
      if (w != 0) g[0] += w * (z(ax.i + 1, ay.i + dj) - z(ax.i, ay.i + dj)) / cellsize;
    }
  if (ay.inside)
    for (int di = 0; di < 2; ++di) {
      const real w = di ? ax.f : 1 - ax.f;
      if (w != 0) g[1] += w * (z(ax.i + di, ay.i + 1) - z(ax.i + di, ay.i)) / cellsize;
    }
  return g;
}

}  // namespace sphswe::io

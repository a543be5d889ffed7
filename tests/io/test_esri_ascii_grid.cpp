// ESRI ASCII rasters: header variants (corner/centre, key case and order), row order (the file
// lists the north row first), bilinear interpolation and gradient exact on a plane, clamping
// outside the centres, nodata, and malformed files (messages name the file and the line).
#include <doctest/doctest.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "sphswe/core/error.hpp"
#include "sphswe/io/esri_ascii_grid.hpp"
#include "support/temp_dir.hpp"
#include "support/input_error.hpp"

using namespace sphswe;
using namespace sphswe::io;
namespace fs = std::filesystem;

namespace {

// tests/data/esri_plane_4x3.asc samples z = 10 + 0.1 (x - 100) - 0.2 (y - 200) at the centres of
// 4 x 3 cells of size 10 whose south-west corner is (100, 200).
real plane(real x, real y) { return 10 + 0.1 * (x - 100) - 0.2 * (y - 200); }
const fs::path plane_file = fs::path(SPHSWE_TEST_DATA_DIR) / "esri_plane_4x3.asc";

/// Temp folders of this test file.
struct TempDir : sphswe::testing::TempDir {
  TempDir() : sphswe::testing::TempDir("sphswe_esri") {}
};

using sphswe::testing::check_input_error;

const std::string rows = "5.5 6.5 7.5 8.5\n7.5 8.5 9.5 10.5\n9.5 10.5 11.5 12.5\n";

}  // namespace

TEST_CASE("header and row order: the first row in the file is the northernmost") {
  const EsriAsciiGrid g = read_esri_ascii_grid(plane_file);
  CHECK(g.ncols == 4);
  CHECK(g.nrows == 3);
  CHECK(g.cellsize == 10);
  CHECK(g.x_centre0 == 105);
  CHECK(g.y_centre0 == 205);
  REQUIRE(g.nodata);
  CHECK(*g.nodata == -9999);
  REQUIRE(g.values.size() == 12);
  for (std::size_t row = 0; row < g.nrows; ++row)
    for (std::size_t col = 0; col < g.ncols; ++col) {
      const real x = g.x_centre0 + col * g.cellsize, y = g.y_centre0 + row * g.cellsize;
      CHECK(g.at(col, row) == doctest::Approx(plane(x, y)).epsilon(1e-15));
      CHECK(g.values[row * g.ncols + col] == g.at(col, row));
    }
  CHECK(g.at(0, 0) == 9.5);   // south-west: the first value of the file's LAST line
  CHECK(g.at(0, 2) == 5.5);   // north-west: the file's first value
  CHECK(g.at(3, 2) == 8.5);
}

TEST_CASE("header variants: centre keys, any case and order, CRLF, no nodata, wrapped rows") {
  TempDir dir;
  const EsriAsciiGrid ref = read_esri_ascii_grid(plane_file);
  const auto same = [&](const EsriAsciiGrid& g) {
    CHECK(g.ncols == ref.ncols);
    CHECK(g.nrows == ref.nrows);
    CHECK(g.x_centre0 == ref.x_centre0);
    CHECK(g.y_centre0 == ref.y_centre0);
    CHECK(g.cellsize == ref.cellsize);
    CHECK(g.values == ref.values);
  };
  same(read_esri_ascii_grid(dir.write("centre.asc", "NCOLS 4\nNROWS 3\nXLLCENTER 105\nYLLCENTER 205\nCELLSIZE 10\n" + rows)));
  same(read_esri_ascii_grid(dir.write("order.asc", "cellsize 10\nyllCorner 200\nnrows 3\nXllCenter 105\nncols 4\n" + rows)));
  std::string crlf = "ncols 4\r\nnrows 3\r\nxllcorner 100\r\nyllcorner 200\r\ncellsize 10\r\n";
  for (char c : rows) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const EsriAsciiGrid g = read_esri_ascii_grid(dir.write("crlf.asc", crlf));
  same(g);
  CHECK_FALSE(g.nodata);
  same(read_esri_ascii_grid(dir.write(
      "wrapped.asc", "ncols 4\nnrows 3\nxllcorner 100\nyllcorner 200\ncellsize 10\n\n5.5 6.5 7.5\n8.5 7.5 8.5 9.5 10.5\n9.5 10.5\n11.5 12.5\n")));
}

TEST_CASE("bilinear and gradient are exact on a plane; clamped outside the centres") {
  const EsriAsciiGrid g = read_esri_ascii_grid(plane_file);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<real> x(105, 135), y(205, 225);
  real worst = 0, worst_gradient = 0;
  for (int k = 0; k < 10000; ++k) {
    const real px = x(rng), py = y(rng);
    worst = std::max(worst, std::abs(g.bilinear(px, py) - plane(px, py)));
    const auto d = g.gradient(px, py);
    worst_gradient = std::max({worst_gradient, std::abs(d[0] - 0.1), std::abs(d[1] + 0.2)});
  }
  // Including the centres' box edges and corners.
  for (const auto& [px, py] : std::vector<std::array<real, 2>>{{105, 205}, {135, 225}, {135, 205}, {115, 225}, {125, 215}}) {
    worst = std::max(worst, std::abs(g.bilinear(px, py) - plane(px, py)));
    const auto d = g.gradient(px, py);
    worst_gradient = std::max({worst_gradient, std::abs(d[0] - 0.1), std::abs(d[1] + 0.2)});
  }
  MESSAGE("plane: largest bilinear error " << worst << ", largest gradient error " << worst_gradient);
  CHECK(worst < 1e-12);
  CHECK(worst_gradient < 1e-12);

  // Outside the centres' box the value is that of the nearest point of the box, and the slope
  // across the clamped direction is 0.
  CHECK(g.bilinear(100, 210) == doctest::Approx(plane(105, 210)).epsilon(1e-14));
  CHECK(g.bilinear(-1e6, 210) == doctest::Approx(plane(105, 210)).epsilon(1e-14));
  CHECK(g.bilinear(140, 230) == doctest::Approx(plane(135, 225)).epsilon(1e-14));
  CHECK(g.bilinear(120, 190) == doctest::Approx(plane(120, 205)).epsilon(1e-14));
  auto d = g.gradient(100, 210);
  CHECK(d[0] == 0);
  CHECK(d[1] == doctest::Approx(-0.2).epsilon(1e-12));
  d = g.gradient(120, 300);
  CHECK(d[0] == doctest::Approx(0.1).epsilon(1e-12));
  CHECK(d[1] == 0);
  d = g.gradient(0, 0);
  CHECK(d == std::array<real, 2>{0, 0});
}

TEST_CASE("bilinear: piecewise, not global, on a non-planar raster") {
  // z = x y at the centres is reproduced exactly by bilinear interpolation inside each cell.
  TempDir dir;
  const auto g = read_esri_ascii_grid(
      dir.write("xy.asc", "ncols 3\nnrows 2\nxllcenter 0\nyllcenter 0\ncellsize 1\n0 1 2\n0 0 0\n"));
  real worst = 0;
  for (real x = 0; x <= 2; x += 0.125)
    for (real y = 0; y <= 1; y += 0.125) {
      worst = std::max(worst, std::abs(g.bilinear(x, y) - x * y));
      const auto d = g.gradient(x, y);
      // d/dx = y everywhere; d/dy = x inside (continuous in x).
      worst = std::max({worst, std::abs(d[0] - y), std::abs(d[1] - x)});
    }
  MESSAGE("z = x y: largest bilinear/gradient error " << worst);
  CHECK(worst < 1e-14);
}

TEST_CASE("nodata corners make bilinear and gradient throw") {
  TempDir dir;
  const auto g = read_esri_ascii_grid(dir.write(
      "hole.asc", "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 2\nnodata_value -9999\n1 2 3\n4 -9999 6\n7 8 9\n"));
  CHECK(g.at(1, 1) == -9999);
  CHECK(g.at(0, 2) == 1);
  check_input_error([&] { (void)g.bilinear(2.5, 2.5); }, {"(2.5, 2.5)", "nodata", "column 1, row 1"});
  check_input_error([&] { (void)g.gradient(4.5, 4.5); }, {"(4.5, 4.5)", "nodata"});
  // Cells away from the hole, and the hole's edge lines where its weight is 0, are fine.
  CHECK(g.bilinear(1, 1) == 7);
  CHECK(g.bilinear(1, 4) == doctest::Approx(2.5));  // column 0, halfway between 4 (y = 3) and 1 (y = 5)
  CHECK(g.bilinear(3, 1) == 8);                       // the hole's column, on the south row's centre line
  CHECK(g.bilinear(5.5, 4) == doctest::Approx(4.5));  // clamped east of the last column: between 6 and 3
}

TEST_CASE("malformed files: InputError naming the file, the line and what was expected") {
  TempDir dir;
  const std::string head = "ncols 4\nnrows 3\nxllcorner 100\nyllcorner 200\ncellsize 10\n";
  const auto bad = [&](const std::string& name, const std::string& text, std::vector<std::string> needles) {
    const fs::path file = dir.write(name, text);
    needles.push_back(file.string() + ":");
    check_input_error([&] { read_esri_ascii_grid(file); }, needles);
  };
  bad("missing.asc", "ncols 4\nnrows 3\nxllcorner 100\ncellsize 10\n" + rows, {":5:", "missing", "yllcorner or yllcenter"});
  bad("missing_all.asc", "", {"missing", "ncols"});
  bad("duplicate.asc", "ncols 4\nnrows 3\nxllcorner 100\nxllcenter 105\nyllcorner 200\ncellsize 10\n" + rows,
      {":4:", "xllcenter", "line 3"});
  bad("duplicate2.asc", "ncols 4\nNCOLS 4\nnrows 3\nxllcorner 100\nyllcorner 200\ncellsize 10\n" + rows, {":2:", "NCOLS"});
  bad("unknown.asc", "ncols 4\nnrows 3\nxllcorner 100\nyllcorner 200\ndx 10\n" + rows, {":5:", "unknown header key 'dx'"});
  bad("header_nan.asc", "ncols 4\nnrows three\n", {":2:", "nrows", "number", "'three'"});
  bad("header_count.asc", "ncols 4 5\n", {":1:", "exactly one number"});
  bad("cellsize.asc", "ncols 4\nnrows 3\nxllcorner 100\nyllcorner 200\ncellsize 0\n" + rows, {":5:", "cellsize", "> 0"});
  bad("cellsize_neg.asc", "ncols 4\nnrows 3\nxllcorner 100\nyllcorner 200\ncellsize -2\n" + rows, {":5:", "> 0"});
  bad("ncols.asc", "ncols 4.5\nnrows 3\nxllcorner 100\nyllcorner 200\ncellsize 10\n" + rows, {":1:", "whole number"});
  bad("value.asc", head + "5.5 6.5 7.5 8.5\n7.5 8.5 x9 10.5\n9.5 10.5 11.5 12.5\n",
      {":7:", "expected a finite number", "row 2, column 3", "'x9'"});
  bad("short_row.asc", head + "5.5 6.5 7.5 8.5\n7.5 8.5 9.5\n9.5 10.5 11.5 12.5\n", {":7:", "row 2 has 3 values", "ncols = 4"});
  bad("long_row.asc", head + "5.5 6.5 7.5 8.5 1\n7.5 8.5 9.5 10.5\n9.5 10.5 11.5 12.5\n", {":6:", "row 1 has 5 values"});
  bad("few_rows.asc", head + "5.5 6.5 7.5 8.5\n7.5 8.5 9.5 10.5\n", {":7:", "row 3 is missing", "expected nrows = 3"});
  bad("many_rows.asc", head + rows + "1 2 3 4\n", {":9:", "row 4 is beyond nrows = 3"});
  check_input_error([&] { read_esri_ascii_grid(dir.path / "absent.asc"); }, {"absent.asc", "cannot be opened"});
}

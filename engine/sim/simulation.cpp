#include "sphswe/sim/simulation.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "sphswe/core/error.hpp"
#include "sphswe/io/json_writer.hpp"
#include "sphswe/io/progress.hpp"
#include "sphswe/io/result_writer.hpp"
#include "sphswe/simd/batch.hpp"
#include "sphswe/io/esri_ascii_grid.hpp"
#include "sphswe/swe1d/reach_model.hpp"
#include "sphswe/swe2d/region_model.hpp"

namespace sphswe::sim {
namespace {

// The probe files' names (README "Output"): probes/<prefix><name>....csv. A run removes an
// earlier run's files with these prefixes before it writes its own.
constexpr std::string_view gauge_prefix = "gauge_", profile_prefix = "profile_", boundary_prefix = "boundary_";

swe1d::CrossSection section_from(const io::Params& station) {
  const std::string& shape = station.string("shape");
  try {
    if (station.was_given("walls") && shape != "rectangular")
      station.fail("walls", "goes with shape = \"rectangular\" only");
    if (shape == "rectangular")
      return swe1d::CrossSection::rectangular(station.real("bottom_width"), station.string("walls") == "smooth");
    if (shape == "trapezoidal") {
      const real slope = station.real("side_slope");
      return swe1d::CrossSection::trapezoidal(station.real("bottom_width"), slope, slope);
    }
    const auto points = station.pairs("points");
    std::vector<std::array<real, 2>> yz(points.begin(), points.end());
    return swe1d::CrossSection::surveyed(std::move(yz));
  } catch (const InputError& e) {
    station.fail(shape == "surveyed" ? "points" : "shape", e.what());
  }
}

/// An open boundary from its [[reach.boundary]] / [[region.boundary]] table. The keys each kind
/// uses are checked here: a key given that the kind does not use is an error, not ignored.
/// `manning` and `bed_slope` (the bed's fall in the outward direction) serve normal_depth.
boundary::BoundaryCondition boundary_condition_from(const io::Params& t, real manning, real bed_slope) {
  boundary::BoundaryCondition bc;
  bc.name = t.string("name");
  const std::string& kind = t.string("kind");
  using K = boundary::Kind;
  bc.kind = kind == "discharge"              ? K::discharge
            : kind == "stage"                ? K::stage
            : kind == "rating"               ? K::rating
            : kind == "normal_depth"         ? K::normal_depth
            : kind == "supercritical_inflow" ? K::supercritical_inflow
                                             : K::free;
  const std::vector<std::string> data_keys{"discharge", "hydrograph", "depth",          "level",
                                           "stage",     "rating",     "slope",          "relaxation_time"};
  std::vector<std::string> used;
  auto table = [&](const char* key) {
    try {
      const auto points = t.pairs(key);
      return boundary::Table(std::vector<std::array<real, 2>>(points.begin(), points.end()));
    } catch (const InputError& e) {
      t.fail(key, e.what());
    }
  };
  auto constant = [](real v) { return boundary::Table({{0, v}}); };
  auto one_of = [&](std::vector<std::string> keys) {
    std::string given;
    int count = 0;
    for (const std::string& k : keys)
      if (t.was_given(k)) {
        given = k;
        ++count;
      }
    std::string list;
    for (std::size_t k = 0; k < keys.size(); ++k) list += (k ? (k + 1 == keys.size() ? " or '" : ", '") : "'") + keys[k] + "'";
    if (count != 1) t.fail("", "kind '" + kind + "' needs exactly one of " + list);
    used.insert(used.end(), keys.begin(), keys.end());
    return given;
  };
  if (bc.kind == K::discharge || bc.kind == K::supercritical_inflow) {
    const std::string q = one_of({"discharge", "hydrograph"});
    bc.discharge = q == "discharge" ? constant(t.real("discharge")) : table("hydrograph");
    if (q == "hydrograph")
      for (const auto& p : t.pairs("hydrograph"))
        if (p[1] < 0) t.fail("hydrograph", "discharges must be >= 0 (this boundary lets water in)");
  }
  if (bc.kind == K::supercritical_inflow) {
    one_of({"depth"});
    bc.depth = constant(t.real("depth"));
    if (!(t.real("depth") > 0)) t.fail("depth", "must be > 0");
  }
  if (bc.kind == K::stage) {
    const std::string d = one_of({"depth", "level", "stage"});
    if (d == "depth") bc.depth = constant(t.real("depth"));
    else if (d == "level") bc.level = constant(t.real("level"));
    else bc.level = table("stage");
  }
  if (bc.kind == K::rating) {
    one_of({"rating"});
    bc.rating = table("rating");
    const auto points = t.pairs("rating");
    if (points.size() < 2) t.fail("rating", "needs at least 2 (level, Q) points");
    for (std::size_t k = 1; k < points.size(); ++k)
      if (points[k][1] < points[k - 1][1]) t.fail("rating", "discharge must not fall as the level rises");
  }
  if (bc.kind == K::normal_depth) {
    used.push_back("slope");
    bc.friction_slope = t.was_given("slope") ? t.real("slope") : bed_slope;
    if (!(bc.friction_slope > 0))
      t.fail("slope", "normal_depth needs a positive slope (the bed falls " + std::to_string(bed_slope) +
                          " towards the boundary; give 'slope')");
    bc.manning = manning;
    if (!(manning > 0)) t.fail("kind", "normal_depth needs a Manning n > 0 on the reach or region");
  }
  if (bc.kind == K::free) {
    used.push_back("relaxation_time");
    bc.relaxation_time = t.real("relaxation_time");
  }
  for (const std::string& k : data_keys)
    if (t.was_given(k) && std::find(used.begin(), used.end(), k) == used.end())
      t.fail(k, "does not apply to kind '" + kind + "'");
  return bc;
}

/// The [physics] and [neighbour] parameters both models share.
sim::SchemeConfig scheme_config(const io::Params& root) {
  const io::Params physics = root.table("physics");
  const io::Params neighbour = root.table("neighbour");
  sim::SchemeConfig config;
  config.gravity = physics.real("gravity");
  config.alpha = physics.real("alpha");
  config.beta = physics.real("beta");
  config.depth_by_summation = physics.string("depth_method") == "summation";
  config.h_factor = physics.real("h_factor");
  config.split_thin = physics.boolean("split");
  config.rest_threshold = physics.real("rest_threshold");
  config.hybrid_pressure = physics.string("pressure") == "well_balanced";
  config.sort.every_steps = neighbour.integer("sort_every");
  config.sort.skin_fraction = neighbour.real("skin");
  config.sort.h_growth = neighbour.real("h_growth");
  return config;
}

std::unique_ptr<swe1d::ReachModel> build_reach_model(const io::Params& root) {
  const std::vector<io::Params> reach_tables = root.table_array("reach");
  if (reach_tables.empty()) return nullptr;
  swe1d::Solver1DConfig config;
  static_cast<sim::SchemeConfig&>(config) = scheme_config(root);
  config.h_cap_factor = root.table("physics").real("h_cap_factor");

  std::vector<swe1d::ReachSetup> setups;
  for (const io::Params& table : reach_tables) {
    const auto centreline_pairs = table.pairs("centreline");
    std::vector<std::array<real, 2>> centreline(centreline_pairs.begin(), centreline_pairs.end());
    if (centreline.size() < 2) table.fail("centreline", "needs at least 2 points");

    // The deepest initial water sets the section tables' range (they extend vertically beyond).
    real deepest = 0;
    std::vector<swe1d::InitialPiece> pieces;
    for (const io::Params& init : table.table_array("initial")) {
      swe1d::InitialPiece piece;
      piece.from = init.real("from");
      piece.to = init.real("to");
      if (!(piece.to > piece.from)) init.fail("to", "must be greater than 'from'");
      const bool has_depth = init.was_given("depth"), has_level = init.was_given("level");
      if (has_depth == has_level) init.fail("", "give exactly one of 'depth' and 'level'");
      if (init.was_given("velocity") && init.was_given("discharge"))
        init.fail("", "give at most one of 'velocity' and 'discharge'");
      if (has_depth) piece.depth = init.real("depth");
      else piece.level = init.real("level");
      if (init.was_given("level_slope") && !has_level) init.fail("level_slope", "goes with 'level', not 'depth'");
      piece.level_slope = init.real("level_slope");
      if (init.was_given("velocity")) piece.velocity = init.real("velocity");
      if (init.was_given("discharge")) piece.discharge = init.real("discharge");
      deepest = std::max(deepest, has_depth ? init.real("depth") : std::abs(init.real("level")));
      pieces.push_back(piece);
    }
    std::vector<swe1d::StationSeries::Station> stations;
    const std::vector<io::Params> station_tables = table.table_array("station");
    if (station_tables.empty()) table.fail("", "needs at least one [[reach.station]] cross-section");
    for (const io::Params& st : station_tables) {
      if (!stations.empty() && !(st.real("s") > stations.back().chainage))
        st.fail("s", "stations must be in increasing chainage");
      stations.push_back({st.real("s"), section_from(st), st.real("invert")});
    }
    std::vector<swe1d::BedFeature> features;
    for (const io::Params& bf : table.table_array("bed_feature")) {
      const std::string& kind = bf.string("kind");
      swe1d::BedFeature f;
      f.kind = kind == "gaussian"         ? swe1d::BedFeature::Kind::gaussian
               : kind == "step"           ? swe1d::BedFeature::Kind::step
               : kind == "parabolic_bump" ? swe1d::BedFeature::Kind::parabolic_bump
                                          : swe1d::BedFeature::Kind::bowl;
      f.centre = bf.real("centre");
      f.height = bf.real("height");
      f.width = bf.real("width");
      features.push_back(f);
    }
    swe1d::StationSeries sections(stations, std::max(real(4) * deepest, real(2)));
    std::shared_ptr<swe1d::Reach> reach;
    try {
      reach = std::make_shared<swe1d::Reach>(table.string("name"), centreline, std::move(sections), features);
    } catch (const InputError& e) {
      table.fail("centreline", e.what());
    }
    swe1d::ReachSetup setup;
    setup.reach = reach;
    setup.manning = table.real("manning");
    setup.initial = pieces;
    setup.spacing = table.real("spacing");
    setup.equal_mass = table.string("layout") == "equal_mass";
    if (setup.spacing > 0.5 * reach->length()) table.fail("spacing", "is more than half the reach length");
    for (const io::Params& b : table.table_array("boundary")) {
      const bool upstream = b.string("end") == "upstream";
      auto& slot = upstream ? setup.upstream_boundary : setup.downstream_boundary;
      if (slot) b.fail("end", "the " + b.string("end") + " end already has a boundary");
      const real ds = std::min(setup.spacing, 0.5 * reach->length());
      // The bed's fall towards the end (normal_depth's default slope).
      const real fall = upstream ? reach->end_slope(true, ds) : -reach->end_slope(false, ds);
      slot = boundary_condition_from(b, setup.manning, fall);
    }
    for (const io::Params& link : root.table_array("interface")) {
      if (link.string("reach") != reach->name()) continue;
      const bool upstream = link.string("end") == "upstream";
      auto& slot = upstream ? setup.upstream_boundary : setup.downstream_boundary;
      if (slot) link.fail("end", "the " + link.string("end") + " end of reach '" + reach->name() + "' already has a boundary");
      slot = boundary::BoundaryCondition{};
      slot->name = link.string("name") + "_1d";
      slot->kind = boundary::Kind::interface;
    }
    setups.push_back(setup);
  }
  return std::make_unique<swe1d::ReachModel>(std::move(setups), config);
}

/// A closed outline from its points and the [[region.arc]] entries that name it.
geometry::Outline outline_from(const io::Params& table, const std::string& outline_name,
                               const std::vector<io::Params>& arcs) {
  const auto points = table.pairs("outline");
  std::vector<geometry::Point> vertices(points.begin(), points.end());
  std::vector<geometry::ArcSpec> specs;
  for (const io::Params& arc : arcs) {
    if (arc.string("outline") != outline_name) continue;
    const auto centre = arc.reals("centre");
    if (centre.size() != 2) arc.fail("centre", "expected 2 numbers (x, y), got " + std::to_string(centre.size()));
    const auto edge = static_cast<std::size_t>(arc.integer("edge"));
    if (edge >= vertices.size()) arc.fail("edge", "outline '" + outline_name + "' has only " + std::to_string(vertices.size()) + " edges");
    specs.push_back({edge, {centre[0], centre[1]}, arc.string("direction") == "ccw"});
  }
  try {
    return geometry::Outline(std::move(vertices), std::move(specs));
  } catch (const InputError& e) {
    table.fail("outline", e.what());
  }
}

std::unique_ptr<swe2d::RegionModel> build_region_model(const io::Params& root) {
  const std::vector<io::Params> region_tables = root.table_array("region");
  if (region_tables.empty()) return nullptr;
  swe2d::Solver2DConfig config;
  static_cast<sim::SchemeConfig&>(config) = scheme_config(root);
  config.h_cap_factor = root.table("physics").real("h_cap_factor_2d");
  config.regulariser_anisotropy = root.table("physics").real("regulariser_anisotropy_2d");
  config.eddy_viscosity = root.table("physics").real("eddy_viscosity_2d");
  config.depth_consistency = root.table("physics").real("depth_consistency_2d");
  config.shifting = root.table("physics").real("shifting_2d");
  // Shifted particles keep the continuity depth of where they were: without the depth tied to
  // the arrangement it drifts from what their spacing holds (the coupled uniform channel's
  // discharge read 14 % high), so the one needs the other (by summation the depth is the
  // arrangement's anyway).
  if (config.shifting > 0 && !(config.depth_consistency > 0) && !config.depth_by_summation)
    root.table("physics").fail("shifting_2d", "needs physics.depth_consistency_2d > 0 (the depth follows the shifted "
                                              "arrangement) or depth_method = \"summation\"; got depth_consistency_2d = 0");
  config.elder_coefficient = root.table("physics").real("elder_coefficient_2d");

  std::vector<swe2d::RegionSetup> setups;
  for (const io::Params& table : region_tables) {
    swe2d::RegionSetup setup;
    setup.name = table.string("name");
    setup.spacing = table.real("spacing");
    setup.equal_mass = table.string("layout") == "equal_mass";
    setup.manning = table.real("manning");
    setup.wall_layers = static_cast<int>(table.integer("wall_layers"));
    const std::vector<io::Params> arcs = table.table_array("arc");
    std::vector<geometry::Outline> islands;
    auto wall_setup = [](const io::Params& t) {
      swe2d::WallSetup w;
      const std::string& kind = t.string("wall");
      w.kind = kind == "mirror" ? swe2d::WallKind::mirror : kind == "repellent" ? swe2d::WallKind::repellent
                                                                                 : swe2d::WallKind::dummy;
      w.no_slip = t.string("slip") == "no_slip";
      // The repellent force is radial from points on the wall: it has no tangential part to hold.
      if (w.no_slip && w.kind == swe2d::WallKind::repellent)
        t.fail("slip", "repellent walls are free slip only (no_slip needs wall = \"dummy\" or \"mirror\")");
      return w;
    };
    setup.walls.push_back(wall_setup(table));
    for (const io::Params& island : table.table_array("island")) {
      if (island.string("name") == "outer") island.fail("name", "'outer' names the region's own outline");
      islands.push_back(outline_from(island, island.string("name"), arcs));
      setup.walls.push_back(wall_setup(island));
    }
    for (const io::Params& arc : arcs) {
      bool known = arc.string("outline") == "outer";
      for (const io::Params& island : table.table_array("island")) known = known || island.string("name") == arc.string("outline");
      if (!known) arc.fail("outline", "no island named '" + arc.string("outline") + "' (nor 'outer')");
    }
    geometry::Outline outer = outline_from(table, "outer", arcs);
    try {
      setup.domain = std::make_shared<geometry::Domain>(std::move(outer), std::move(islands));
    } catch (const InputError& e) {
      table.fail("outline", e.what());
    }
    // Bed: plane + optional raster + analytic features.
    const auto slope = table.reals("bed_slope");
    if (slope.size() != 2) table.fail("bed_slope", "expected 2 numbers (dz/dx, dz/dy)");
    std::shared_ptr<const io::EsriAsciiGrid> raster;
    if (!table.string("bed_raster").empty())
      raster = std::make_shared<io::EsriAsciiGrid>(io::read_esri_ascii_grid(table.existing_file("bed_raster")));
    std::vector<swe2d::BedFeature2D> features;
    for (const io::Params& bf : table.table_array("bed_feature")) {
      const std::string& kind = bf.string("kind");
      swe2d::BedFeature2D f;
      using K = swe2d::BedFeature2D::Kind;
      f.kind = kind == "gaussian" ? K::gaussian : kind == "step" ? K::step : kind == "parabolic_bump" ? K::parabolic_bump
               : kind == "bowl"   ? K::bowl : K::cone;
      const auto centre = bf.reals("centre");
      if (centre.size() != 2) bf.fail("centre", "expected 2 numbers (x, y)");
      const auto direction = bf.reals("direction");
      if (direction.size() != 2 || std::hypot(direction[0], direction[1]) == 0)
        bf.fail("direction", "expected 2 numbers (x, y), not both zero");
      f.centre = {centre[0], centre[1]};
      f.direction = {direction[0], direction[1]};
      f.height = bf.real("height");
      f.width = bf.real("width");
      features.push_back(f);
    }
    setup.bed = std::make_shared<swe2d::Bed2D>(table.real("bed_elevation"), std::array<real, 2>{slope[0], slope[1]},
                                               std::move(features), raster);
    for (const io::Params& init : table.table_array("initial")) {
      swe2d::InitialWater2D piece;
      const bool has_depth = init.was_given("depth"), has_level = init.was_given("level");
      if (has_depth == has_level) init.fail("", "give exactly one of 'depth' and 'level'");
      if (has_depth) piece.depth = init.real("depth");
      else piece.level = init.real("level");
      if ((init.was_given("level_curvature") || init.was_given("level_centre")) && !has_level)
        init.fail("level_curvature", "goes with 'level', not 'depth'");
      piece.level_curvature = init.real("level_curvature");
      const auto centre = init.reals("level_centre");
      if (centre.size() != 2) init.fail("level_centre", "expected 2 numbers (x, y)");
      piece.level_centre = {centre[0], centre[1]};
      const auto velocity = init.reals("velocity");
      if (velocity.size() != 2) init.fail("velocity", "expected 2 numbers (u, v)");
      piece.velocity = {velocity[0], velocity[1]};
      if (!init.pairs("polygon").empty()) {
        const auto points = init.pairs("polygon");
        try {
          piece.polygon = geometry::Outline(std::vector<geometry::Point>(points.begin(), points.end()));
        } catch (const InputError& e) {
          init.fail("polygon", e.what());
        }
      }
      setup.initial.push_back(piece);
    }
    const auto box = setup.domain->bounding_box();
    if (setup.spacing > 0.25 * std::min(box[1][0] - box[0][0], box[1][1] - box[0][1]))
      table.fail("spacing", "is more than a quarter of the region's smaller extent");
    // The edge an open boundary or an interface (table t) names: straight, dummy walls, free.
    const auto& edges = setup.domain->outer().edges();
    auto open_edge = [&](const io::Params& t) {
      const auto edge = static_cast<std::size_t>(t.integer("edge"));
      if (edge >= edges.size())
        t.fail("edge", "region '" + setup.name + "' has only " + std::to_string(edges.size()) + " outline edges (0 to " +
                           std::to_string(edges.size() - 1) + ")");
      if (edges[edge].arc)
        t.fail("edge", "edge " + std::to_string(edge) + " is an arc; open boundaries and interfaces need a straight edge");
      if (table.string("wall") != "dummy")
        t.fail("edge", "open boundaries and interfaces need wall = \"dummy\" on the region's outline");
      for (const swe2d::OpenEdgeSetup& other : setup.open_edges)
        if (other.edge == edge) t.fail("edge", "edge " + std::to_string(edge) + " already has a boundary");
      return edge;
    };
    for (const io::Params& b : table.table_array("boundary")) {
      const std::size_t edge = open_edge(b);
      // The bed's fall across the edge, outwards (normal_depth's default slope).
      const geometry::Edge& e = edges[edge];
      const geometry::Point mid{0.5 * (e.a[0] + e.b[0]), 0.5 * (e.a[1] + e.b[1])};
      const geometry::Point in = setup.domain->nearest_wall(mid).normal;  // into the water
      const real step = setup.spacing;
      const real fall = (setup.bed->elevation(mid[0] + step * in[0], mid[1] + step * in[1]) - setup.bed->elevation(mid[0], mid[1])) / step;
      setup.open_edges.push_back({edge, boundary_condition_from(b, setup.manning, fall)});
    }
    for (const io::Params& link : root.table_array("interface")) {
      if (link.string("region") != setup.name) continue;
      const std::size_t edge = open_edge(link);
      boundary::BoundaryCondition bc;
      bc.name = link.string("name") + "_2d";
      bc.kind = boundary::Kind::interface;
      setup.open_edges.push_back({edge, bc});
    }
    setups.push_back(std::move(setup));
  }
  for (std::size_t r = 0; r < setups.size(); ++r)
    for (std::size_t q = 0; q < r; ++q)
      if (setups[q].name == setups[r].name) region_tables[r].fail("name", "two regions are named '" + setups[r].name + "'");
  return std::make_unique<swe2d::RegionModel>(std::move(setups), config);
}

std::string time_tag(real t) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << t;
  return out.str();
}

}  // namespace

/// Gauges and profiles: where they sit, which model samples them, their open CSV files.
struct Simulation::Probes {
  struct Gauge {
    std::string name;
    const Model* model;
    ProbePoint point;
    std::ofstream file;
  };
  struct Profile {
    std::string name;
    const Model* model;
    std::vector<ProbePoint> points;
    std::vector<real> times;
    std::size_t next = 0;
  };
  std::vector<Gauge> gauges;
  std::vector<Profile> profiles;
  /// probes/boundary_<name>.csv per open boundary, in the order of boundary_samples().
  std::vector<std::pair<const Model*, std::vector<std::ofstream>>> boundary_files;
  std::filesystem::path folder;
  real next_gauge_time = 0, gauge_interval = 0.1;

  void open_boundary_files(const std::vector<std::unique_ptr<Model>>& models) {
    for (const auto& model : models) {
      std::vector<std::ofstream> files;
      for (const BoundarySample& b : model->boundary_samples()) {
        files.emplace_back(folder / (std::string(boundary_prefix) + b.name + ".csv"));
        files.back() << "time [s],depth [m],level [m],discharge [m^3/s],inflow [m^3],outflow [m^3]\n"
                     << "# " << model->key() << " open boundary '" << b.name
                     << "': boundary state; discharge into the domain; cumulative volumes in and out\n";
      }
      if (!files.empty()) boundary_files.emplace_back(model.get(), std::move(files));
    }
  }
  void sample_gauges(real time) {
    for (Gauge& g : gauges) {
      g.file << std::setprecision(10) << time;
      for (real v : g.model->sample(g.point)) g.file << ',' << std::setprecision(10) << v;
      g.file << '\n';
    }
    for (auto& [model, files] : boundary_files) {
      const std::vector<BoundarySample> samples = model->boundary_samples();
      for (std::size_t k = 0; k < samples.size() && k < files.size(); ++k)
        files[k] << std::setprecision(10) << time << ',' << samples[k].depth << ',' << samples[k].level << ','
                 << samples[k].discharge << ',' << samples[k].inflow << ',' << samples[k].outflow << '\n';
    }
  }
  void flush() {
    for (Gauge& g : gauges) g.file.flush();
    for (auto& entry : boundary_files)
      for (std::ofstream& f : entry.second) f.flush();
  }
  /// Earliest pending profile time after `time`, or +inf.
  real next_profile_time() const {
    real t = std::numeric_limits<real>::infinity();
    for (const Profile& p : profiles)
      if (p.next < p.times.size()) t = std::min(t, p.times[p.next]);
    return t;
  }
  void write_profiles_due(real time, real tolerance) {
    for (Profile& p : profiles) {
      while (p.next < p.times.size() && p.times[p.next] <= time + tolerance) {
        const ProbeColumns cols = p.model->probe_columns();
        std::ofstream out(folder / (std::string(profile_prefix) + p.name + "_t" + time_tag(p.times[p.next]) + ".csv"));
        out << "s [m],x [m],y [m]";
        for (std::size_t c = 0; c < cols.names.size(); ++c) out << ',' << cols.names[c] << " [" << cols.units[c] << ']';
        out << "\n# time = " << std::setprecision(10) << time << " s\n";
        for (const ProbePoint& point : p.points) {
          out << std::setprecision(10) << point.s << ',' << point.x << ',' << point.y;
          for (real v : p.model->sample(point)) out << ',' << std::setprecision(10) << v;
          out << '\n';
        }
        ++p.next;
      }
    }
  }
};

Simulation::Simulation(const io::CaseFile& case_file) : case_file_(case_file) {
  const io::Params root = case_file_.root;
  case_name_ = root.table("case").string("name");
  if (case_name_.empty() || case_name_.find('/') != std::string::npos)
    root.table("case").fail("name", "must be a non-empty name without '/'");
  // Boundary names name their output files (probes/boundary_<name>.csv): one per case.
  std::vector<std::string> boundary_names;
  for (const char* owner : {"reach", "region"})
    for (const io::Params& table : root.table_array(owner))
      for (const io::Params& b : table.table_array("boundary")) {
        if (std::find(boundary_names.begin(), boundary_names.end(), b.string("name")) != boundary_names.end())
          b.fail("name", "another open boundary is already named '" + b.string("name") + "'");
        boundary_names.push_back(b.string("name"));
      }
  for (const io::Params& link : root.table_array("interface")) {
    for (const char* side : {"_1d", "_2d"})
      if (std::find(boundary_names.begin(), boundary_names.end(), link.string("name") + side) != boundary_names.end())
        link.fail("name", "an open boundary or interface is already named '" + link.string("name") + side + "'");
    if (std::find(boundary_names.begin(), boundary_names.end(), link.string("name")) != boundary_names.end())
      link.fail("name", "another interface is already named '" + link.string("name") + "'");
    boundary_names.push_back(link.string("name"));
    boundary_names.push_back(link.string("name") + "_1d");
    boundary_names.push_back(link.string("name") + "_2d");
  }
  if (auto reaches = build_reach_model(root)) models_.push_back(std::move(reaches));
  if (auto regions = build_region_model(root)) models_.push_back(std::move(regions));
  if (models_.empty()) root.fail("", "the case has no model: add at least one [[reach]] or [[region]]");
  swe1d::ReachModel* reaches = nullptr;
  swe2d::RegionModel* regions = nullptr;
  for (const auto& m : models_) {
    if (!reaches) reaches = dynamic_cast<swe1d::ReachModel*>(m.get());
    if (!regions) regions = dynamic_cast<swe2d::RegionModel*>(m.get());
  }
  build_coupler(root, reaches, regions);
  // Probes are resolved (and checked) here, so `sphswe check` catches bad ones; run() only
  // opens their files. A probe names a reach (1D, sampled at chainage s) or a region (2D,
  // sampled at x, y).
  auto region_of_probe = [&](const io::Params& p) -> std::size_t {
    if (!regions) p.fail("region", "the case has no [[region]]");
    try {
      return regions->region_index(p.string("region"));
    } catch (const InputError& e) {
      p.fail("region", e.what());
    }
  };
  auto reach_of_probe = [&](const io::Params& p) -> std::size_t {
    if (!reaches) p.fail("reach", "the case has no [[reach]]");
    try {
      return reaches->reach_index(p.string("reach"));
    } catch (const InputError& e) {
      p.fail("reach", e.what());
    }
  };
  auto one_of_reach_region = [](const io::Params& p) {
    if (p.string("reach").empty() == p.string("region").empty())
      p.fail("", "give exactly one of 'reach' (1D) and 'region' (2D)");
    return !p.string("reach").empty();
  };
  for (const io::Params& g : root.table_array("gauge")) {
    if (one_of_reach_region(g)) {
      const std::size_t r = reach_of_probe(g);
      if (g.real("s") < 0 || g.real("s") > reaches->reach(r).length()) g.fail("s", "is outside the reach");
      const auto xy = reaches->reach(r).position(g.real("s"));
      gauge_sites_.push_back({g.string("name"), reaches, {g.string("reach"), g.real("s"), xy[0], xy[1]}});
    } else {
      const std::size_t r = region_of_probe(g);
      if (!regions->region(r).domain->contains({g.real("x"), g.real("y")}))
        g.fail("x", "(x, y) = (" + std::to_string(g.real("x")) + ", " + std::to_string(g.real("y")) +
                        ") is outside the region's outline");
      gauge_sites_.push_back({g.string("name"), regions, {g.string("region"), 0, g.real("x"), g.real("y")}});
    }
  }
  for (const io::Params& p : root.table_array("profile")) {
    for (real t : p.reals("times"))
      if (t < 0) p.fail("times", "times must be >= 0");
    const auto samples = static_cast<std::size_t>(p.integer("samples"));
    if (one_of_reach_region(p)) {
      const std::size_t r = reach_of_probe(p);
      const real length = reaches->reach(r).length();
      if (p.real("from") < 0 || p.real("from") > length) p.fail("from", "is outside the reach (0 to " + std::to_string(length) + " m)");
      if (p.real("to") > length) p.fail("to", "is past the reach end (" + std::to_string(length) + " m)");
      if (p.real("to") >= 0 && p.real("to") <= p.real("from")) p.fail("to", "must be greater than 'from'");
      ProfileLine line{p.string("name"), reaches, {}, p.reals("times")};
      const swe1d::Reach& reach = reaches->reach(r);
      const real from = p.real("from"), to = p.real("to") < 0 ? length : p.real("to");
      for (std::size_t k = 0; k < samples; ++k) {
        const real s = from + (to - from) * static_cast<real>(k) / static_cast<real>(samples - 1);
        const auto xy = reach.position(s);
        line.points.push_back({reach.name(), s, xy[0], xy[1]});
      }
      std::sort(line.times.begin(), line.times.end());
      profile_lines_.push_back(std::move(line));
    } else {
      region_of_probe(p);
      const auto points = p.pairs("line");
      if (points.size() < 2) p.fail("line", "a 2D profile needs a polyline of at least 2 points");
      std::vector<real> cumulative{0};
      for (std::size_t k = 1; k < points.size(); ++k)
        cumulative.push_back(cumulative.back() + std::hypot(points[k][0] - points[k - 1][0], points[k][1] - points[k - 1][1]));
      if (!(cumulative.back() > 0)) p.fail("line", "has zero length");
      ProfileLine line{p.string("name"), regions, {}, p.reals("times")};
      // Samples evenly spread by length along the polyline; s is the distance along it.
      std::size_t segment = 1;
      for (std::size_t k = 0; k < samples; ++k) {
        const real s = cumulative.back() * static_cast<real>(k) / static_cast<real>(samples - 1);
        while (segment + 1 < points.size() && cumulative[segment] < s) ++segment;
        const real span = cumulative[segment] - cumulative[segment - 1];
        const real t = span > 0 ? std::clamp((s - cumulative[segment - 1]) / span, real(0), real(1)) : 0;
        const real x = points[segment - 1][0] + t * (points[segment][0] - points[segment - 1][0]);
        const real y = points[segment - 1][1] + t * (points[segment][1] - points[segment - 1][1]);
        line.points.push_back({p.string("region"), s, x, y});
      }
      std::sort(line.times.begin(), line.times.end());
      profile_lines_.push_back(std::move(line));
    }
  }
}

Simulation::~Simulation() = default;

std::string Simulation::describe() const {
  std::ostringstream out;
  for (const auto& m : models_)
    out << m->key() << ": " << m->water_particle_count() << " particles"
        << (m->store().size() != m->water_particle_count()
                ? " (+ " + std::to_string(m->store().size() - m->water_particle_count()) + " wall particles)"
                : std::string())
        << ", volume " << std::setprecision(12)
        << m->stored_volume() << " m^3\n";
  return out.str();
}

void Simulation::build_coupler(const io::Params& root, swe1d::ReachModel* reaches, swe2d::RegionModel* regions) {
  const std::vector<io::Params> tables = root.table_array("interface");
  if (tables.empty()) return;
  std::vector<couple::InterfaceLink> links;
  for (const io::Params& t : tables) {
    if (!reaches) t.fail("reach", "the case has no [[reach]]");
    if (!regions) t.fail("region", "the case has no [[region]]");
    std::size_t r = 0, g = 0;
    try {
      r = reaches->reach_index(t.string("reach"));
    } catch (const InputError& e) {
      t.fail("reach", e.what());
    }
    try {
      g = regions->region_index(t.string("region"));
    } catch (const InputError& e) {
      t.fail("region", e.what());
    }
    // The reach's section must be the 2D channel's: its top width equals the edge's length.
    const swe1d::Reach& reach = reaches->reach(r);
    const real s_end = t.string("end") == "upstream" ? 0 : reach.length();
    const real width = reach.sections().top_width(reach.sections().blend_at(s_end), 0.5);
    const real length = regions->region(g).domain->outer().edges()[static_cast<std::size_t>(t.integer("edge"))].length();
    if (std::abs(width - length) > 0.02 * length) {
      std::ostringstream msg;
      msg << "the section of reach '" << reach.name() << "' at its " << t.string("end") << " end is " << number_text(width)
          << " m wide (top width at 0.5 m depth) but edge " << t.integer("edge") << " of region '"
          << regions->region(g).name << "' is " << number_text(length) << " m long; they must match within 2 %";
      t.fail("edge", msg.str());
    }
    links.push_back({t.string("name"), reaches, t.string("name") + "_1d", regions, t.string("name") + "_2d"});
  }
  coupler_ = std::make_unique<couple::Coupler>(std::move(links));
}

void Simulation::build_graph() {
  // One step: neighbours -> predict -> derive_mid [-> couple_mid] -> rates_mid -> correct ->
  // derive_end [-> couple_end] -> rates_end. Stages of different models share no fields, so the
  // graph lets them run side by side; the coupler (couple/coupler.hpp) joins them between
  // derive and rates, and a case without interfaces has no coupler node.
  for (StepPhase phase : sim::step_phases) {
    if (coupler_ && phase == StepPhase::rates_mid) graph_.add_stage(coupler_->stage("couple_mid", context_, 0.5));
    if (coupler_ && phase == StepPhase::rates_end) graph_.add_stage(coupler_->stage("couple_end", context_, 1.0));
    for (auto& m : models_) graph_.add_stage(m->stage(phase, context_));
  }
  graph_.build();
  graph_built_ = true;
}

std::vector<std::pair<std::string, double>> Simulation::stage_seconds() const {
  std::vector<std::pair<std::string, double>> out;
  if (!graph_built_) return out;
  for (std::size_t k = 0; k < graph_.stage_count(); ++k) out.emplace_back(graph_.stage(k).name, graph_.stage_seconds(k));
  return out;
}

std::string Simulation::describe_stage_graph() {
  if (!graph_built_) build_graph();
  return graph_.describe();
}

RunSummary Simulation::run(const RunOptions& options) {
  const io::Params root = case_file_.root;
  const io::Params time_table = root.table("time");
  const real t_end = time_table.real("end");
  const real cfl = time_table.real("cfl");
  const real output_interval = time_table.real("output_interval");
  const std::int64_t max_steps = time_table.integer("max_steps");
  const real min_dt = time_table.real("min_dt");
  const bool write_frames = root.table("output").boolean("frames");
  const real tolerance = 1e-9 * std::max(t_end, real(1));

  const std::filesystem::path out_dir = options.out_dir.empty() ? std::filesystem::path("out") / case_name_ : options.out_dir;
  std::filesystem::create_directories(out_dir / "probes");
  // A summary from an earlier run must not stand for this one until it succeeds.
  std::filesystem::remove(out_dir / "summary.json");
  // Nor the probe files of an earlier run that this one does not write (another case, a gauge
  // since removed): they would read as this run's. Other files in the folder are left alone.
  for (const auto& entry : std::filesystem::directory_iterator(out_dir / "probes")) {
    const std::string name = entry.path().filename().string();
    const bool probe_file = entry.is_regular_file() && entry.path().extension() == ".csv" &&
                            (name.starts_with(gauge_prefix) || name.starts_with(profile_prefix) || name.starts_with(boundary_prefix));
    if (probe_file) std::filesystem::remove(entry.path());
  }

  std::vector<const Model*> model_view;
  std::size_t particles_1d = 0, particles_2d = 0;
  for (auto& m : models_) {
    m->initialise();
    model_view.push_back(m.get());
  }
  if (coupler_) {
    // The interface buffers need the other model's state before the first rates.
    coupler_->exchange();
    for (auto& m : models_) m->initialise();
  }
  auto count_particles = [&] {
    particles_1d = particles_2d = 0;
    for (auto& m : models_) (m->key() == "1d" ? particles_1d : particles_2d) += m->water_particle_count();
  };
  count_particles();
  if (!graph_built_) build_graph();

  // Probes.
  Probes probes;
  probes.folder = out_dir / "probes";
  probes.gauge_interval = root.table("output").real("gauge_interval");
  for (const GaugeSite& site : gauge_sites_) {
    const ProbeColumns columns = site.model->probe_columns();
    Probes::Gauge gauge{site.name, site.model, site.point, {}};
    gauge.file.open(probes.folder / (std::string(gauge_prefix) + gauge.name + ".csv"));
    gauge.file << "time [s]";
    for (std::size_t c = 0; c < columns.names.size(); ++c)
      gauge.file << ',' << columns.names[c] << " [" << columns.units[c] << ']';
    gauge.file << "\n# " << (site.model->key() == "1d" ? "reach " : "region ") << site.point.reach;
    if (site.model->key() == "1d") gauge.file << ", s = " << site.point.s << " m";
    gauge.file << ", x = " << site.point.x << " m, y = " << site.point.y << " m\n";
    probes.gauges.push_back(std::move(gauge));
  }
  for (const ProfileLine& line : profile_lines_)
    probes.profiles.push_back({line.name, line.model, line.points, line.times, 0});
  probes.open_boundary_files(models_);

  ResultWriter writer(out_dir, case_name_, case_file_.resolved_key_values(), case_file_.resolved_toml());
  VolumeLedger ledger;
  ProgressReporter progress(t_end, options.quiet);

  std::vector<const ParticleStore*> sets;
  auto write_output = [&](real t, std::int64_t step) {
    for (auto& m : models_) m->refresh_output_fields();
    if (write_frames) {
      sets.clear();
      for (auto& m : models_) sets.push_back(&m->store());
      writer.write_frame(t, step, sets);
    }
    ledger.record(t, model_view);
    ledger.write_csv(out_dir / "ledger.csv");
    probes.flush();
  };

  real t = 0;
  std::int64_t steps = 0;
  std::int64_t particle_steps = 0;
  const auto wall_start = std::chrono::steady_clock::now();
  auto wall_seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  auto write_summary = [&](const std::string& status, const std::string& message) {
    JsonObject summary;
    const double wall = wall_seconds();
    count_particles();
    summary.set("case", case_name_);
    summary.set("status", status);
    if (!message.empty()) summary.set("message", message);
    summary.set("particles_1d", static_cast<std::int64_t>(particles_1d));
    summary.set("particles_2d", static_cast<std::int64_t>(particles_2d));
    summary.set("steps", steps);
    summary.set("simulated_time_s", t);
    summary.set("wall_time_s", wall);
    summary.set("particle_steps_per_s", wall > 0 ? static_cast<double>(particle_steps) / wall : 0.0);
    summary.set("threads", static_cast<std::int64_t>(
                               tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
    summary.set("xsimd_arch", simd_arch_name());
    // Wall time inside each stage of the step graph (StageGraph's clocks), for tuning runs: with
    // more than one thread, stages that run side by side overlap, so these need not sum to the wall.
    JsonObject stages;
    for (const auto& [name, seconds] : stage_seconds()) stages.set(name, seconds);
    summary.set_object("stage_seconds", stages);
    const auto& rows = ledger.rows();
    summary.set("final_volume_error", rows.empty() ? 0.0 : rows.back().relative_closure);
    summary.set("worst_volume_error", ledger.worst_relative_closure());
    summary.set("sphswe_version", SPHSWE_VERSION);
    summary.write_atomically(out_dir / "summary.json");
  };

  real next_output = output_interval;
  try {
    for (auto& m : models_) m->check_health(t);
    probes.sample_gauges(t);
    probes.next_gauge_time = probes.gauge_interval;
    probes.write_profiles_due(t, tolerance);
    write_output(t, 0);
    while (t < t_end - tolerance) {
      if (steps >= max_steps)
        throw NumericalFailure("stopped after time.max_steps = " + std::to_string(max_steps) + " steps at t = " +
                               std::to_string(t) + " s");
      real dt = std::numeric_limits<real>::infinity();
      const Model* limiting = nullptr;
      for (auto& m : models_) {
        const real model_dt = m->stable_dt(cfl);
        if (model_dt < dt) {
          dt = model_dt;
          limiting = m.get();
        }
      }
      if (!(dt >= min_dt)) {
        std::ostringstream msg;
        msg << "time-step collapse at t = " << t << " s: stable dt = " << dt << " s < time.min_dt = " << min_dt
            << " s; " << (limiting ? limiting->describe_limiting_particle(cfl) : std::string("no particle"));
        throw NumericalFailure(msg.str());
      }
      // Land exactly on output, profile and end times.
      const real next_event = std::min({next_output, probes.next_profile_time(), t_end});
      if (t + dt > next_event - tolerance) dt = next_event - t;
      else if (t + 1.5 * dt > next_event) dt = 0.5 * (next_event - t);  // avoid a sliver step
      context_.time = t;
      context_.dt = dt;
      graph_.run();
      t += dt;
      ++steps;
      for (auto& m : models_) {
        particle_steps += static_cast<std::int64_t>(m->water_particle_count());
        m->check_health(t);
      }
      if (t >= probes.next_gauge_time - tolerance) {
        probes.sample_gauges(t);
        while (probes.next_gauge_time <= t + tolerance) probes.next_gauge_time += probes.gauge_interval;
      }
      probes.write_profiles_due(t, tolerance);
      if (t >= next_output - tolerance || t >= t_end - tolerance) {
        write_output(t, steps);
        while (next_output <= t + tolerance) next_output += output_interval;
      }
      progress.update(t, steps);
    }
    progress.finish(t, steps);
  } catch (const NumericalFailure& failure) {
    progress.break_line();
    // Keep what was computed: the ledger and probes so far, and a summary saying it failed.
    try {
      ledger.record(t, model_view);
      ledger.write_csv(out_dir / "ledger.csv");
      probes.flush();
      write_summary("numerical_failure", failure.what());
    } catch (...) {
    }
    throw;
  }
  writer.close();
  write_summary("completed", "");
  RunSummary summary;
  summary.status = "completed";
  summary.steps = steps;
  summary.simulated_time = t;
  summary.wall_seconds = wall_seconds();
  summary.worst_relative_closure = ledger.worst_relative_closure();
  count_particles();
  summary.particles_1d = particles_1d;
  summary.particles_2d = particles_2d;
  return summary;
}

}  // namespace sphswe::sim

#include "sphswe/sim/case_schema.hpp"

namespace sphswe::sim {

using namespace sphswe::io;

namespace {

/// [[reach.boundary]] and [[region.boundary]]: an open boundary (boundary/boundary_condition.hpp).
TableSpec boundary_table(bool two_d) {
  TableSpec b{.name = "boundary",
              .description = two_d ? "an open boundary on a straight edge of the region's outline"
                                   : "an open end of the reach (ends without one are walls)"};
  b.keys = {string_key("name", "boundary name: probes/boundary_<name>.csv")};
  if (two_d)
    b.keys.push_back(integer_key("edge", "1", "outline edge index: edge k runs from point k to point k+1").at_least(0));
  else
    b.keys.push_back(string_key("end", "which end of the reach").one_of({"upstream", "downstream"}));
  b.keys.insert(
      b.keys.end(),
      {string_key("kind", "discharge: subcritical inflow Q; stage: depth or level given; rating: outflow Q(level); "
                          "normal_depth: outflow by Manning's formula at slope 'slope'; supercritical_inflow: Q and "
                          "depth given; free: nothing imposed (extrapolated, supercritical outflow)")
           .one_of({"discharge", "stage", "rating", "normal_depth", "supercritical_inflow", "free"}),
       real_key("discharge", "m^3/s", "discharge, supercritical_inflow: constant inflow Q (or give 'hydrograph')", 0.0)
           .at_least(0),
       pair_list_key("hydrograph", "s, m^3/s", "discharge, supercritical_inflow: inflow (t, Q), linear between points", {}),
       real_key("depth", "m", "stage, supercritical_inflow: depth above the bed at the boundary", 0.0).at_least(0),
       real_key("level", "m", "stage: water-surface level (or give 'depth' or 'stage')", 0.0),
       pair_list_key("stage", "s, m", "stage: level hydrograph (t, level), linear between points", {}),
       pair_list_key("rating", "m, m^3/s", "rating: outflow (level, Q), Q non-decreasing", {}),
       real_key("slope", "1", "normal_depth: energy slope (0: the bed slope at the boundary)", 0.0).at_least(0),
       real_key("relaxation_time", "s",
                "free: averaging time of the incoming characteristic; > 0 makes a subcritical outflow absorbing "
                "(waves much shorter than it leave without reflection); 0: plain extrapolation",
                0.0)
           .at_least(0)});
  return b;
}

TableSpec build_schema() {
  TableSpec case_table{.name = "case", .description = "what the case is", .required = true};
  case_table.keys = {string_key("name", "case name: names the default output folder out/<name>/"),
                     string_key("description", "one line on what the case shows", "")};

  TableSpec time{.name = "time", .description = "time stepping and output times", .required = true};
  time.keys = {real_key("end", "s", "simulated end time").above(0),
               real_key("cfl", "1", "Courant number: dt = cfl min h / (|u| + c)", 0.8).above(0).at_most(1),
               real_key("output_interval", "s", "interval between frames in result.h5 and ledger rows", 1.0).above(0),
               integer_key("max_steps", "1", "stop with an error after this many steps", 100000000).at_least(1),
               real_key("min_dt", "s", "a stable step below this is a time-step collapse (exit 3)", 1e-9).above(0)};

  TableSpec physics{.name = "physics", .description = "SPH shallow-water scheme (MODEL.md sections 1-3)"};
  physics.keys = {
      real_key("gravity", "m/s^2", "gravitational acceleration", 9.81).above(0),
      real_key("alpha", "1", "artificial viscosity coefficient (Monaghan)", 0.2).at_least(0),
      real_key("beta", "1", "water-level diffusion coefficient (Antuono et al. 2012)", 0.2).at_least(0),
      string_key("depth_method", "depth (1D: area) by the continuity equation or by kernel summation",
                 "continuity")
          .one_of({"continuity", "summation"}),
      real_key("h_factor", "1", "smoothing length over particle spacing", 1.3).range(0.8, 3),
      real_key("h_cap_factor", "1",
               "cap on h as a multiple of the largest initial h (cells follow the capped h; thinner "
               "particles split)",
               8.0)
          .at_least(1),
      bool_key("split", "split particles whose h would pass the cap (thin fronts and shorelines keep resolution)",
               true),
      string_key("pressure",
                 "pressure gradient: conservative (pair-antisymmetric), or well_balanced (the conservative "
                 "form's regularising part fades out where water is at rest, so a lake at rest stays exactly at rest)",
                 "well_balanced")
          .one_of({"conservative", "well_balanced"}),
      real_key("rest_threshold", "1",
               "well_balanced: |u|/c and h |d level/ds| / d below which water counts as at rest", 1e-3)
          .above(0),
      real_key("h_cap_factor_2d", "1",
               "2D: cap on h as a multiple of the largest initial h (the 2D grid's cells follow the cap, so "
               "one shallow particle must not coarsen them much; thinner particles split)",
               4.0)
          .at_least(1),
      real_key("regulariser_anisotropy_2d", "1",
               "2D: how anisotropic a neighbourhood's moments may be (eigenvalue spread over their mean) and "
               "still be corrected in full by the pressure regulariser's tensor renormalisation; 0 gives the "
               "scalar renormalisation",
               0.05)
          .range(0, 1),
      real_key("depth_consistency_2d", "1",
               "2D: rate, in units of c / h, at which moving water's depth relaxes to the depth its "
               "particles' arrangement implies (each one's power cell); 0: off, the depth by continuity alone",
               0.0)
          .range(0, 1),
      real_key("shifting_2d", "1",
               "2D: particle shifting coefficient A: moving water's particles move by -A h |U| dt grad C "
               "each step (C = sum_j V_j W_ij; Lind et al. 2012), depth and velocity with them, not at "
               "edges of the water, near shores or across bores; needs depth_consistency_2d > 0 (the depth "
               "follows the moved arrangement) or depth by summation, and wants particles of about one volume; "
               "0: off",
               0.0)
          .range(0, 10),
      real_key("eddy_viscosity_2d", "m^2/s",
               "2D: constant depth-averaged eddy viscosity nu_0 of the turbulence closure "
               "nu_t = nu_0 + elder_coefficient_2d u* d (0 and 0: no closure, the inviscid model)",
               0.0)
          .at_least(0),
      real_key("elder_coefficient_2d", "1",
               "2D: lambda of the bed-shear part lambda u* d of the eddy viscosity (Elder 1959; u* = sqrt(g) n |U| / "
               "d^(1/6), Manning); depth-averaged models take about 0.1-1",
               0.0)
          .range(0, 10)};

  TableSpec neighbour{.name = "neighbour", .description = "neighbour search and Morton re-sorting"};
  neighbour.keys = {integer_key("sort_every", "steps", "re-sort at least this often", 100).at_least(1),
                    real_key("skin", "1", "fraction of the cell size kept for motion between sorts", 0.2).range(0.01, 0.8),
                    real_key("h_growth", "1", "growth of h allowed between sorts", 0.1).range(0, 1)};

  TableSpec output{.name = "output", .description = "what is written besides frames, ledger and summary"};
  output.keys = {bool_key("frames", "write particle frames to result.h5/result.xdmf", true),
                 real_key("gauge_interval", "s", "sampling interval of gauges", 0.1).above(0)};

  TableSpec station{.name = "station", .description = "a cross-section at a chainage of the reach"};
  station.keys = {
      real_key("s", "m", "chainage of the station", 0.0).at_least(0),
      string_key("shape", "section shape").one_of({"rectangular", "trapezoidal", "surveyed"}),
      real_key("bottom_width", "m", "bottom width (rectangular, trapezoidal)", 1.0).at_least(0),
      real_key("side_slope", "1", "bank slope, horizontal per vertical (trapezoidal)", 0.0).at_least(0),
      string_key("walls", "rectangular: rough walls add to the wetted perimeter; smooth walls take no friction "
                          "(R = A / bottom width, as a 2D region's free-slip walls)", "rough")
          .one_of({"rough", "smooth"}),
      pair_list_key("points", "m", "surveyed section: (y across, z elevation) points, y increasing", {}),
      real_key("invert", "m", "bed (invert) elevation at the station", 0.0)};

  TableSpec bed_feature{.name = "bed_feature", .description = "an analytic addition to the bed elevation"};
  bed_feature.keys = {string_key("kind", "gaussian: h exp(-(s-c)^2/(2w^2)); step: h for s >= c; "
                                         "parabolic_bump: h (1 - ((s-c)/w)^2) for |s-c| < w; bowl: h ((s-c)^2/w^2 - 1)")
                          .one_of({"gaussian", "step", "parabolic_bump", "bowl"}),
                      real_key("centre", "m", "chainage of the centre (step: of the step)"),
                      real_key("height", "m", "height (bowl: depth h0 of the bowl)"),
                      real_key("width", "m", "gaussian: standard deviation; bump: half width; bowl: a", 1.0).above(0)};

  TableSpec initial{.name = "initial", .description = "initial water on [from, to) of the reach; later entries win"};
  initial.keys = {real_key("from", "m", "start chainage", 0.0), real_key("to", "m", "end chainage", 1e30),
                  real_key("depth", "m", "depth above the bed (give depth or level)", 0.0).at_least(0),
                  real_key("level", "m", "water-surface level at 'from' (give depth or level)", 0.0),
                  real_key("level_slope", "1", "level: change of level per metre of chainage (a planar surface)", 0.0),
                  real_key("velocity", "m/s", "velocity (give velocity or discharge)", 0.0),
                  real_key("discharge", "m^3/s", "discharge (give velocity or discharge)", 0.0)};

  TableSpec reach{.name = "reach", .description = "a 1D reach: centreline, sections, bed, initial water"};
  reach.keys = {string_key("name", "reach name (gauges and profiles refer to it)"),
                pair_list_key("centreline", "m", "centreline polyline (x, y); chainage runs from the first point"),
                real_key("spacing", "m", "particle spacing (equal_mass: where the area is largest)").above(0),
                string_key("layout", "equal_mass: equal particle volumes; uniform: equal spacing", "equal_mass")
                    .one_of({"equal_mass", "uniform"}),
                real_key("manning", "s/m^(1/3)", "Manning roughness n", 0.0).at_least(0)};
  reach.table_arrays = {station, bed_feature, initial, boundary_table(false)};

  TableSpec arc{.name = "arc", .description = "an edge of the region's outline (or of an island) that is a circular arc"};
  arc.keys = {string_key("outline", "'outer' for the region's outline, else the name of an island", "outer"),
              integer_key("edge", "1", "edge index: edge k runs from point k to point k+1 (the last closes to point 0)")
                  .at_least(0),
              real_list_key("centre", "m", "centre (x, y) of the arc: both end points must lie on one circle around it"),
              string_key("direction", "turning sense from point k to point k+1", "ccw").one_of({"ccw", "cw"})};

  TableSpec island{.name = "island", .description = "an island or obstacle inside the region: a closed outline"};
  island.keys = {string_key("name", "island name ([[region.arc]] refers to it)"),
                 pair_list_key("outline", "m", "closed outline (x, y) of the island (straight edges; arcs by [[region.arc]])"),
                 string_key("slip", "wall condition around the island", "free").one_of({"free", "no_slip"}),
                 string_key("wall", "wall particles around the island: dummy (Adami et al. 2012), mirror (ghost "
                                    "images) or repellent (Monaghan & Kos 1999; free slip only)", "dummy")
                     .one_of({"dummy", "mirror", "repellent"})};

  TableSpec bed_feature_2d{.name = "bed_feature", .description = "an analytic addition to the region's bed elevation"};
  bed_feature_2d.keys = {
      string_key("kind", "gaussian: h exp(-r^2/(2w^2)); step: h where (p - c).direction >= 0; parabolic_bump: "
                         "h (1 - r^2/w^2) for r < w; bowl: h (r^2/w^2 - 1); cone: h (1 - r/w) for r < w")
          .one_of({"gaussian", "step", "parabolic_bump", "bowl", "cone"}),
      real_list_key("centre", "m", "centre (x, y) (step: a point on the step line)"),
      real_key("height", "m", "height (bowl: depth h0 of the bowl)"),
      real_key("width", "m", "gaussian: standard deviation; bump, cone: radius; bowl: a", 1.0).above(0),
      real_list_key("direction", "1", "step: direction (x, y) towards the raised side", {1.0, 0.0})};

  TableSpec initial_2d{.name = "initial", .description = "initial water of the region; later entries win"};
  initial_2d.keys = {
      pair_list_key("polygon", "m", "closed polygon (x, y) the water fills (empty: the whole region)", {}),
      real_key("depth", "m", "depth above the bed (give depth or level)", 0.0).at_least(0),
      real_key("level", "m", "water-surface level at level_centre (give depth or level)", 0.0),
      real_key("level_curvature", "1/m",
               "level: a paraboloid surface, level + level_curvature |p - level_centre|^2 (Thacker's bowl)", 0.0),
      real_list_key("level_centre", "m", "level: centre (x, y) of the paraboloid surface", {0.0, 0.0}),
      real_list_key("velocity", "m/s", "velocity (u, v)", {0.0, 0.0})};

  TableSpec region{.name = "region", .description = "a 2D region: outline, islands, bed, initial water"};
  region.keys = {
      string_key("name", "region name (gauges and profiles refer to it)"),
      pair_list_key("outline", "m", "closed outline (x, y) of the region (straight edges; arcs by [[region.arc]])"),
      real_key("spacing", "m", "particle lattice spacing (fluid and wall particles; equal_mass: of the deepest water)")
          .above(0),
      string_key("layout", "uniform: one lattice of the spacing; equal_mass: equal particle volumes, the spacing "
                           "growing as sqrt(d_max / d) for each [[region.initial]] given by depth, its lattice "
                           "fitted to the piece's box", "uniform")
          .one_of({"uniform", "equal_mass"}),
      real_key("manning", "s/m^(1/3)", "Manning roughness n", 0.0).at_least(0),
      string_key("slip", "wall condition on the outline", "free").one_of({"free", "no_slip"}),
      string_key("wall", "wall particles on the outline: dummy (Adami et al. 2012), mirror (ghost images) or "
                         "repellent (Monaghan & Kos 1999; free slip only)", "dummy")
          .one_of({"dummy", "mirror", "repellent"}),
      integer_key("wall_layers", "1", "layers of dummy wall particles (each one spacing thick)", 3).range(1, 8),
      real_key("bed_elevation", "m", "bed: elevation of the base plane at (0, 0)", 0.0),
      real_list_key("bed_slope", "1", "bed: slope (dz/dx, dz/dy) of the base plane", {0.0, 0.0}),
      string_key("bed_raster", "bed: ESRI ASCII grid (.asc) added to the plane, path relative to the case file", "")};
  region.table_arrays = {arc, island, bed_feature_2d, initial_2d, boundary_table(true)};

  TableSpec gauge{.name = "gauge", .description = "a time series at a point"};
  gauge.keys = {string_key("name", "gauge name: probes/gauge_<name>.csv"),
                string_key("reach", "1D: the reach the gauge is on", ""),
                string_key("region", "2D: the region the gauge is in", ""), real_key("s", "m", "1D: chainage", 0.0),
                real_key("x", "m", "2D: x", 0.0), real_key("y", "m", "2D: y", 0.0)};

  TableSpec profile{.name = "profile", .description = "values along a line at given times"};
  profile.keys = {string_key("name", "profile name: probes/profile_<name>_t<time>.csv"),
                  string_key("reach", "1D: the reach to sample along", ""),
                  string_key("region", "2D: the region to sample in", ""),
                  pair_list_key("line", "m", "2D: polyline (x, y) to sample along, samples spread evenly by length", {}),
                  real_key("from", "m", "1D: first chainage", 0.0),
                  real_key("to", "m", "1D: last chainage (negative: the reach end)", -1.0),
                  integer_key("samples", "1", "number of sample points", 1001).at_least(2),
                  real_list_key("times", "s", "times at which the profile is written")};

  TableSpec interface{.name = "interface",
                      .description = "a 1D-2D interface: a reach end joined to a straight edge of a region's outline "
                                     "(couple/coupler.hpp); the reach's section must match the edge"};
  interface.keys = {string_key("name", "interface name: probes/boundary_<name>_1d.csv and _2d.csv"),
                    string_key("reach", "the reach whose end it joins"),
                    string_key("end", "which end of the reach").one_of({"upstream", "downstream"}),
                    string_key("region", "the region whose edge it joins"),
                    integer_key("edge", "1", "outline edge index of the region: edge k runs from point k to point k+1")
                        .at_least(0)};

  TableSpec root{.name = "", .description = "a sphswe case file"};
  root.tables = {case_table, time, physics, neighbour, output};
  root.table_arrays = {reach, region, interface, gauge, profile};
  return root;
}

}  // namespace

const TableSpec& case_schema() {
  static const TableSpec schema = build_schema();
  return schema;
}

}  // namespace sphswe::sim

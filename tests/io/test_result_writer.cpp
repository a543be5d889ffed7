#include <doctest/doctest.h>
#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "sphswe/core/error.hpp"
#include "sphswe/core/particle_store.hpp"
#include "sphswe/io/result_reader.hpp"
#include "sphswe/io/result_writer.hpp"

using namespace sphswe;

namespace {

std::filesystem::path fresh_dir(const char* name) {
  auto dir = std::filesystem::temp_directory_path() / ("sphswe_test_result_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t occurrences(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (auto at = text.find(part); at != std::string::npos; at = text.find(part, at + part.size())) ++n;
  return n;
}

FieldRegistry registry_of(const std::vector<FieldInfo>& fields) {
  FieldRegistry registry;
  for (const FieldInfo& info : fields) registry.add(info);
  return registry;
}

ParticleStore make_2d_store() {
  return ParticleStore("particles2d", registry_of({
                                          {"x", "m", "position, x", FieldAccess::hot},
                                          {"y", "m", "position, y", FieldAccess::hot},
                                          {"d", "m", "water depth", FieldAccess::hot},
                                          {"u", "m/s", "depth-averaged velocity, x", FieldAccess::hot},
                                          {"v", "m/s", "depth-averaged velocity, y", FieldAccess::hot},
                                          {"zb", "m", "bed elevation", FieldAccess::cold},
                                          {"d_prev", "m", "depth at the previous step", FieldAccess::cold, 0, false},
                                      }));
}

ParticleStore make_1d_store() {
  return ParticleStore("particles1d", registry_of({
                                          {"s", "m", "distance along the channel axis", FieldAccess::hot},
                                          {"x", "m", "position, x", FieldAccess::hot},
                                          {"y", "m", "position, y", FieldAccess::hot},
                                          {"d", "m", "water depth", FieldAccess::hot},
                                          {"u", "m/s", "cross-section mean velocity", FieldAccess::hot},
                                          {"A", "m^2", "wetted cross-section area", FieldAccess::hot},
                                          {"Q", "m^3/s", "discharge", FieldAccess::cold},
                                          {"zb", "m", "bed elevation", FieldAccess::cold},
                                      }));
}

void fill_random(ParticleStore& store, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> value(-1e3, 1e3);
  for (FieldId f = 0; f < store.registry().size(); ++f)
    for (double& v : store.field(f)) v = value(rng);
}

// What a frame should read back as: per set, ids and every output field's values.
struct ExpectedSet {
  std::vector<ParticleId> ids;
  std::map<std::string, std::vector<double>> fields;
};

ExpectedSet snapshot(const ParticleStore& store) {
  ExpectedSet e;
  e.ids.assign(store.ids().begin(), store.ids().end());
  for (FieldId f = 0; f < store.registry().size(); ++f)
    if (store.registry().info(f).output)
      e.fields[store.registry().info(f).name].assign(store.field(f).begin(), store.field(f).end());
  return e;
}

void check_frame(const ResultFrame& frame, const std::vector<const ParticleStore*>& layout,
                 const std::vector<ExpectedSet>& expected) {
  REQUIRE(frame.sets.size() == layout.size());
  for (std::size_t k = 0; k < layout.size(); ++k) {
    const ResultSet* set = frame.find_set(layout[k]->set_name());
    REQUIRE(set != nullptr);
    CHECK(&frame.sets[k] == set);  // in the order written
    const ExpectedSet& e = expected[k];
    CHECK(set->count == static_cast<std::int64_t>(e.ids.size()));
    CHECK(set->ids == e.ids);
    CHECK(set->id_units == "1");
    CHECK_FALSE(set->id_description.empty());
    REQUIRE(set->datasets.size() == e.fields.size());
    // Registry order, output fields only.
    std::size_t position = 0;
    for (const FieldInfo& info : layout[k]->registry().fields()) {
      if (!info.output) {
        CHECK(set->find(info.name) == nullptr);
        continue;
      }
      const ResultDataset& d = set->datasets[position++];
      CHECK(d.name == info.name);
      CHECK(d.units == info.units);
      CHECK(d.description == info.description);
      CHECK(d.values == e.fields.at(info.name));  // bit-exact doubles
    }
  }
}

// Every HDF DataItem in the XDMF names an existing dataset of the stated length.
void check_xdmf_references(const std::string& xdmf, const std::filesystem::path& h5) {
  hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(file >= 0);
  const std::regex item(R"re(<DataItem Dimensions="(\d+)" NumberType="(\w+)" Precision="(\d)" Format="HDF">result\.h5:([^<]+)</DataItem>)re");
  std::size_t checked = 0;
  for (auto it = std::sregex_iterator(xdmf.begin(), xdmf.end(), item); it != std::sregex_iterator(); ++it) {
    const std::string path = (*it)[4];
    CAPTURE(path);
    hid_t dataset = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    REQUIRE(dataset >= 0);
    hid_t space = H5Dget_space(dataset);
    hsize_t dims[1] = {0};
    CHECK(H5Sget_simple_extent_ndims(space) == 1);
    H5Sget_simple_extent_dims(space, dims, nullptr);
    CHECK(std::to_string(dims[0]) == (*it)[1].str());
    hid_t type = H5Dget_type(dataset);
    const bool is_float = H5Tget_class(type) == H5T_FLOAT;
    CHECK(is_float == ((*it)[2].str() == "Float"));
    CHECK(std::to_string(H5Tget_size(type)) == (*it)[3].str());
    H5Tclose(type);
    H5Sclose(space);
    H5Dclose(dataset);
    ++checked;
  }
  H5Fclose(file);
  CHECK(checked > 0);
  CHECK(checked == occurrences(xdmf, "Format=\"HDF\""));
}

}  // namespace

TEST_CASE("result.h5 and result.xdmf round trip over three frames") {
  const auto dir = fresh_dir("roundtrip");
  const auto out = dir / "nested" / "out";  // parents are created
  std::mt19937_64 rng(20240611);

  ParticleStore p2 = make_2d_store();
  ParticleStore p1 = make_1d_store();
  const std::vector<const ParticleStore*> layout = {&p2, &p1};

  const std::vector<std::pair<std::string, std::string>> parameters = {
      {"time.end", "20"}, {"case.name", "bend180"}, {"sph.kernel", "wendland_c2"}, {"output.every", "0.5"}};
  // Over 64 KiB, with quotes and newlines: a big resolved case file must fit in one attribute.
  std::string toml = "# resolved\n[time]\nend = 20\n[case]\nname = \"bend180\"\n";
  while (toml.size() < 100'000) toml += "comment = \"padding \\\" line\"\n";

  std::vector<std::vector<ExpectedSet>> expected;
  const double times[3] = {0.0, 0.5, 1.25};
  const std::int64_t steps[3] = {0, 412, 1033};
  {
    ResultWriter writer(out, "bend180", parameters, toml);
    CHECK(writer.is_open());
    CHECK(writer.h5_path() == out / "result.h5");
    CHECK(std::filesystem::exists(writer.xdmf_path()));  // valid from the start

    // Frame 0: plain sets.
    p2.append(37);
    p1.append(11);
    fill_random(p2, rng);
    fill_random(p1, rng);
    writer.write_frame(times[0], steps[0], layout);
    expected.push_back({snapshot(p2), snapshot(p1)});

    // Frame 1: particles removed and added, so ids are no longer 0..N-1.
    for (std::size_t k = 0; k < p2.size(); k += 3) p2.mark_for_removal(k);
    p2.remove_marked();
    p2.append(5);
    p1.mark_for_removal(0);
    p1.remove_marked();
    fill_random(p2, rng);
    fill_random(p1, rng);
    writer.write_frame(times[1], steps[1], layout);
    expected.push_back({snapshot(p2), snapshot(p1)});

    // A frame is on disk once written: a copy taken now (writer still open) reads back.
    std::filesystem::copy_file(out / "result.h5", dir / "snapshot.h5");
    {
      ResultReader snapshot_reader(dir / "snapshot.h5");
      CHECK(snapshot_reader.frame_count() == 2);
      check_frame(snapshot_reader.read_frame(1), layout, expected[1]);
    }

    // Frame 2: the 1D set is empty; it still gets its group.
    for (std::size_t k = 0; k < p1.size(); ++k) p1.mark_for_removal(k);
    p1.remove_marked();
    fill_random(p2, rng);
    writer.write_frame(times[2], steps[2], layout);
    expected.push_back({snapshot(p2), snapshot(p1)});
    CHECK(writer.frame_count() == 3);
    writer.close();
    CHECK_FALSE(writer.is_open());
    writer.close();  // idempotent
    CHECK_THROWS_AS(writer.write_frame(2.0, 2000, layout), std::logic_error);
  }

  {
    ResultReader reader(out / "result.h5");
    CHECK(reader.format_version() == 1);
    CHECK(reader.case_name() == "bend180");
    CHECK(reader.parameters() == parameters);
    CHECK(reader.parameter("time.end") == "20");
    CHECK_FALSE(reader.parameter("no.such.key").has_value());
    CHECK(reader.resolved_toml() == toml);

    REQUIRE(reader.frame_count() == 3);
    CHECK(reader.frame_names() == std::vector<std::string>{"000000", "000001", "000002"});
    for (std::size_t f = 0; f < 3; ++f) {
      CAPTURE(f);
      const ResultFrame header = reader.frame_header(f);
      CHECK(header.time == times[f]);
      CHECK(header.step == steps[f]);
      CHECK(header.sets.empty());
      const ResultFrame frame = reader.read_frame(f);
      CHECK(frame.index == f);
      CHECK(frame.time == times[f]);
      CHECK(frame.step == steps[f]);
      check_frame(frame, layout, expected[f]);
    }
    CHECK(reader.read_frame(2).find_set("particles1d")->count == 0);
    CHECK(reader.read_frame(2).find_set("particles1d")->find("Q")->values.empty());
    CHECK_THROWS_AS(reader.read_frame(3), std::out_of_range);
  }  // closed, so the plain H5Fopen below does not meet it (HDF5 refuses mixed locking settings)

  // The XDMF: three time steps; the empty 1D set is left out of the last one.
  const std::string xdmf = read_text(out / "result.xdmf");
  CHECK_FALSE(std::filesystem::exists(out / "result.xdmf.tmp"));
  CHECK(xdmf.rfind("<?xml", 0) == 0);
  CHECK(occurrences(xdmf, "CollectionType=\"Temporal\"") == 1);
  CHECK(occurrences(xdmf, "CollectionType=\"Spatial\"") == 3);
  CHECK(occurrences(xdmf, "<Time Value=\"0\"/>") == 1);
  CHECK(occurrences(xdmf, "<Time Value=\"0.5\"/>") == 1);
  CHECK(occurrences(xdmf, "<Time Value=\"1.25\"/>") == 1);
  CHECK(occurrences(xdmf, "<Grid Name=\"particles2d\"") == 3);
  CHECK(occurrences(xdmf, "<Grid Name=\"particles1d\"") == 2);
  CHECK(occurrences(xdmf, "GeometryType=\"X_Y\"") == 5);
  CHECK(occurrences(xdmf, "TopologyType=\"Polyvertex\" NumberOfElements=\"37\" NodesPerElement=\"1\"") == 1);
  CHECK(occurrences(xdmf, "<Attribute Name=\"id\"") == 5);
  CHECK(occurrences(xdmf, "<Attribute Name=\"Q\"") == 2);
  CHECK(occurrences(xdmf, "d_prev") == 0);  // not an output field
  CHECK(occurrences(xdmf, "result.h5:/frames/000002/particles2d/d<") == 1);
  CHECK(occurrences(xdmf, "<Grid") == occurrences(xdmf, "</Grid>"));
  check_xdmf_references(xdmf, out / "result.h5");

  std::filesystem::remove_all(dir);
}

TEST_CASE("moving a writer keeps it usable; destruction closes the file") {
  const auto dir = fresh_dir("move");
  ParticleStore p2 = make_2d_store();
  p2.append(4);
  const ParticleStore* sets[] = {&p2};
  {
    ResultWriter first(dir, "moved", {}, "");
    ResultWriter second = std::move(first);
    CHECK_FALSE(first.is_open());
    CHECK_THROWS_AS(first.write_frame(0, 0, sets), std::logic_error);
    second.write_frame(0.0, 0, sets);
    ResultWriter third(dir / "other", "other", {}, "");
    third = std::move(second);
    third.write_frame(0.1, 10, sets);
  }  // no close(): the destructor must leave a readable file
  ResultReader reader(dir / "result.h5");
  CHECK(reader.frame_count() == 2);
  CHECK(reader.resolved_toml().empty());
  CHECK(reader.parameters().empty());
  CHECK(reader.read_frame(1).step == 10);
  std::filesystem::remove_all(dir);
}

TEST_CASE("set names must be distinct and 'id' is reserved") {
  const auto dir = fresh_dir("invalid");
  ParticleStore a = make_2d_store();
  ParticleStore b = make_2d_store();
  ParticleStore with_id("particles2d", registry_of({{"x", "m", "x"}, {"id", "1", "clash"}}));
  ResultWriter writer(dir, "invalid", {}, "");
  const ParticleStore* twice[] = {&a, &b};
  CHECK_THROWS_AS(writer.write_frame(0, 0, twice), std::invalid_argument);
  const ParticleStore* clash[] = {&with_id};
  CHECK_THROWS_AS(writer.write_frame(0, 0, clash), std::invalid_argument);
  const ParticleStore* good[] = {&a};
  writer.write_frame(0, 0, good);  // the rejected frames left nothing behind
  CHECK(writer.frame_count() == 1);
  CHECK_THROWS_AS(ResultWriter(dir / "x", "c", {{"k", "1"}, {"k", "2"}}, ""), std::invalid_argument);
  CHECK_THROWS_AS(ResultWriter(dir / "x", "c", {{"resolved_toml", "1"}}, ""), std::invalid_argument);
  writer.close();
  CHECK(ResultReader(dir / "result.h5").frame_count() == 1);
  std::filesystem::remove_all(dir);
}

TEST_CASE("an output folder that cannot be created throws with its path") {
  const auto dir = fresh_dir("blocked");
  const auto blocker = dir / "regular_file";
  std::ofstream(blocker) << "not a folder";
  const auto out = blocker / "out";
  try {
    ResultWriter writer(out, "blocked", {}, "");
    FAIL("expected an exception");
  } catch (const std::runtime_error& e) {
    CAPTURE(e.what());
    CHECK(std::string(e.what()).find(out.string()) != std::string::npos);
  }
  // An existing output path that is a file is no folder either.
  CHECK_THROWS_WITH_AS(ResultWriter(blocker, "blocked", {}, ""), doctest::Contains(blocker.string().c_str()),
                       std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST_CASE("the reader rejects missing and non-HDF5 files with InputError") {
  const auto dir = fresh_dir("reader");
  CHECK_THROWS_AS(ResultReader(dir / "missing.h5"), InputError);
  std::ofstream(dir / "junk.h5") << "not hdf5";
  CHECK_THROWS_WITH_AS(ResultReader(dir / "junk.h5"), doctest::Contains("junk.h5"), InputError);
  std::filesystem::remove_all(dir);
}

#include "sphswe/io/result_writer.hpp"

#include <hdf5.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>

#include "sphswe/io/json_writer.hpp"

#ifndef SPHSWE_VERSION
#define SPHSWE_VERSION "unknown"
#endif

#include "sphswe/io/hdf5_handle.hpp"

namespace sphswe {

std::string frame_group_name(std::size_t frame_index) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%06zu", frame_index);
  return buffer;
}

namespace {

constexpr std::int64_t format_version = 1;

using Handle = io::Hdf5Handle;

using io::hdf5_error_detail;

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what) {
  const std::string detail = hdf5_error_detail();
  throw std::runtime_error("result file '" + file.string() + "': " + what + (detail.empty() ? "" : " (HDF5: " + detail + ")"));
}

hid_t check(hid_t id, const std::filesystem::path& file, const std::string& what) {
  if (id < 0) fail(file, what);
  return id;
}

void check(herr_t status, const std::filesystem::path& file, const char* what, const std::string& name) {
  if (status < 0) fail(file, std::string(what) + " '" + name + "'");
}

// Groups that remember the order their members were created in, so the reader lists fields
// in registry order and parameters in the order given.
Handle make_ordered_group(hid_t parent, const std::string& name, const std::filesystem::path& file,
                          const std::string& path_for_messages) {
  Handle gcpl(check(H5Pcreate(H5P_GROUP_CREATE), file, "cannot create a property list"), H5Pclose);
  check(H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), file,
        "cannot set link creation order on", path_for_messages);
  check(H5Pset_attr_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), file,
        "cannot set attribute creation order on", path_for_messages);
  return Handle(check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), file,
                      "cannot create group '" + path_for_messages + "'"),
                H5Gclose);
}

void write_string_attribute(hid_t object, const std::string& name, const std::string& value,
                            const std::filesystem::path& file) {
  Handle type(check(H5Tcopy(H5T_C_S1), file, "cannot create a string type"), H5Tclose);
  // Fixed-length, null-padded, sized to the text (HDF5 has no zero-length strings).
  check(H5Tset_size(type.get(), std::max<std::size_t>(value.size(), 1)), file, "cannot size attribute", name);
  check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), file, "cannot set padding of attribute", name);
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), file, "cannot set character set of attribute", name);
  Handle space(check(H5Screate(H5S_SCALAR), file, "cannot create a dataspace"), H5Sclose);
  Handle attribute(check(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), file,
                         "cannot create attribute '" + name + "'"),
                   H5Aclose);
  check(H5Awrite(attribute.get(), type.get(), value.c_str()), file, "cannot write attribute", name);
}

template <typename T>
void write_scalar_attribute(hid_t object, const std::string& name, hid_t file_type, hid_t memory_type, T value,
                            const std::filesystem::path& file) {
  Handle space(check(H5Screate(H5S_SCALAR), file, "cannot create a dataspace"), H5Sclose);
  Handle attribute(check(H5Acreate2(object, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), file,
                         "cannot create attribute '" + name + "'"),
                   H5Aclose);
  check(H5Awrite(attribute.get(), memory_type, &value), file, "cannot write attribute", name);
}

// A 1-D contiguous dataset of `count` values converted from `memory_type` to `file_type`.
Handle write_vector(hid_t group, const std::string& name, hid_t file_type, hid_t memory_type, const void* data,
                    std::size_t count, const std::filesystem::path& file, const std::string& path_for_messages) {
  const hsize_t dims[1] = {static_cast<hsize_t>(count)};
  Handle space(check(H5Screate_simple(1, dims, nullptr), file, "cannot create a dataspace"), H5Sclose);
  Handle dataset(check(H5Dcreate2(group, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       file, "cannot create dataset '" + path_for_messages + "'"),
                 H5Dclose);
  if (count > 0)
    check(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file, "cannot write dataset",
          path_for_messages);
  return dataset;
}

std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string shortest(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

}  // namespace

struct ResultWriter::Impl {
  std::filesystem::path h5_path, xdmf_path;
  std::string h5_name;  ///< file name as referenced from result.xdmf (same folder)
  std::string case_name;
  Handle file, frames;
  std::size_t frame_count = 0;
  std::set<std::size_t> polyvertex_written;  ///< N of every /xdmf/polyvertex_N in the file
  Handle xdmf_group;
  std::string xdmf_frames;  ///< the per-frame <Grid> elements written so far

  void write_polyvertex(std::size_t count);
  std::string xdmf_frame(std::size_t index, double time, std::span<const ParticleStore* const> sets) const;
  void write_xdmf() const;
};

ResultWriter::ResultWriter(const std::filesystem::path& out_dir, std::string case_name,
                           const std::vector<std::pair<std::string, std::string>>& parameters,
                           const std::string& resolved_toml)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  std::set<std::string> keys;
  for (const auto& [key, value] : parameters)
    if (key == "resolved_toml" || !keys.insert(key).second)
      throw std::invalid_argument("result writer: parameter key '" + key + "' is duplicated or reserved");

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir))
    throw std::runtime_error("cannot create output folder '" + out_dir.string() + "'" +
                             (ec ? ": " + ec.message() : ": not a directory"));
  s.h5_path = out_dir / "result.h5";
  s.xdmf_path = out_dir / "result.xdmf";
  s.h5_name = "result.h5";
  s.case_name = std::move(case_name);

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become exceptions, not stderr noise
  const auto& path = s.h5_path;
  Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), path, "cannot create a property list"), H5Pclose);
  // The 1.8 format: readable by any HDF5 >= 1.8, and it stores attributes over 64 KiB
  // (a long resolved_toml) densely instead of failing.
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18), path, "cannot set format of", path.string());
#if H5_VERSION_GE(1, 10, 7)
  // No lock, so a viewer can open the file while the run goes on (it sees the last flushed frame).
  check(H5Pset_file_locking(fapl.get(), false, true), path, "cannot disable file locking for", path.string());
#endif
  s.file = Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!s.file.valid()) fail(path, "cannot create the file");

  const hid_t root = s.file.get();
  write_string_attribute(root, "format", "sphswe-result", path);
  write_scalar_attribute(root, "format_version", H5T_STD_I64LE, H5T_NATIVE_INT64, format_version, path);
  write_string_attribute(root, "sphswe_version", SPHSWE_VERSION, path);
  write_string_attribute(root, "case", s.case_name, path);

  Handle group = make_ordered_group(root, "parameters", path, "/parameters");
  for (const auto& [key, value] : parameters) write_string_attribute(group.get(), key, value, path);
  write_string_attribute(group.get(), "resolved_toml", resolved_toml, path);
  s.frames = make_ordered_group(root, "frames", path, "/frames");
  check(H5Fflush(root, H5F_SCOPE_GLOBAL), path, "cannot flush", path.string());
  s.write_xdmf();  // a valid (empty) series from the start
}

ResultWriter::~ResultWriter() {
  try {
    close();
  } catch (...) {  // destructors must not throw; call close() to see the error
  }
}

ResultWriter::ResultWriter(ResultWriter&&) noexcept = default;
ResultWriter& ResultWriter::operator=(ResultWriter&& other) noexcept {
  if (this != &other) {
    try {
      close();
    } catch (...) {
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

bool ResultWriter::is_open() const noexcept { return impl_ && impl_->file.valid(); }
std::size_t ResultWriter::frame_count() const noexcept { return impl_ ? impl_->frame_count : 0; }

const std::filesystem::path& ResultWriter::h5_path() const noexcept {
  static const std::filesystem::path none;
  return impl_ ? impl_->h5_path : none;
}
const std::filesystem::path& ResultWriter::xdmf_path() const noexcept {
  static const std::filesystem::path none;
  return impl_ ? impl_->xdmf_path : none;
}

void ResultWriter::close() {
  if (!impl_ || !impl_->file.valid()) return;
  impl_->xdmf_group.reset();
  impl_->frames.reset();
  if (!impl_->file.reset()) fail(impl_->h5_path, "closing failed (data may not be complete)");
}

void ResultWriter::write_frame(double time, std::int64_t step, std::span<const ParticleStore* const> sets) {
  if (!is_open()) throw std::logic_error("result writer: write_frame() on a closed writer");
  Impl& s = *impl_;
  const auto& path = s.h5_path;

  std::set<std::string_view> names;
  for (const ParticleStore* set : sets) {
    if (!set) throw std::invalid_argument("result writer: null particle set");
    if (!names.insert(set->set_name()).second)
      throw std::invalid_argument("result writer: two particle sets named '" + set->set_name() + "'");
    for (const FieldInfo& info : set->registry().fields())
      if (info.output && info.name == "id")
        throw std::invalid_argument("result writer: set '" + set->set_name() + "' has an output field named 'id'");
  }

  const std::string frame_name = frame_group_name(s.frame_count);
  const std::string frame_path = "/frames/" + frame_name;
  try {
    Handle frame = make_ordered_group(s.frames.get(), frame_name, path, frame_path);
    write_scalar_attribute(frame.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, time, path);
    write_scalar_attribute(frame.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, step, path);
    for (const ParticleStore* set : sets) {
      const std::string set_path = frame_path + "/" + set->set_name();
      Handle group = make_ordered_group(frame.get(), set->set_name(), path, set_path);
      const std::size_t n = set->size();
      write_scalar_attribute(group.get(), "count", H5T_STD_I64LE, H5T_NATIVE_INT64, static_cast<std::int64_t>(n), path);
      const FieldRegistry& registry = set->registry();
      for (FieldId f = 0; f < registry.size(); ++f) {
        const FieldInfo& info = registry.info(f);
        if (!info.output) continue;
        static_assert(std::is_same_v<real, double>, "datasets are written as double");
        Handle dataset = write_vector(group.get(), info.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, set->field(f).data(),
                                      n, path, set_path + "/" + info.name);
        write_string_attribute(dataset.get(), "units", info.units, path);
        write_string_attribute(dataset.get(), "description", info.description, path);
      }
      // Ids are counters from 0, far below 2^63: int64 on file reads everywhere (XDMF has no UInt64 in Xdmf2).
      Handle ids = write_vector(group.get(), "id", H5T_STD_I64LE, H5T_NATIVE_UINT64, set->ids().data(), n, path,
                                set_path + "/id");
      write_string_attribute(ids.get(), "units", "1", path);
      write_string_attribute(ids.get(), "description", "stable particle identity (never reused)", path);
      if (n > 0) s.write_polyvertex(n);
    }
    frame.reset();
    check(H5Fflush(s.file.get(), H5F_SCOPE_GLOBAL), path, "cannot flush after", frame_path);
  } catch (...) {
    // Drop the partial frame so the file keeps whole frames only and a retry can reuse the name.
    H5Ldelete(s.frames.get(), frame_name.c_str(), H5P_DEFAULT);
    H5Eclear2(H5E_DEFAULT);
    throw;
  }
  s.xdmf_frames += s.xdmf_frame(s.frame_count, time, sets);
  ++s.frame_count;
  s.write_xdmf();
}

void ResultWriter::Impl::write_polyvertex(std::size_t count) {
  if (polyvertex_written.count(count)) return;
  if (count > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::length_error("result writer: more than 2^31 particles in one set");
  if (!xdmf_group.valid()) xdmf_group = make_ordered_group(file.get(), "xdmf", h5_path, "/xdmf");
  std::vector<std::int32_t> index(count);
  std::iota(index.begin(), index.end(), 0);
  const std::string name = "polyvertex_" + std::to_string(count);
  Handle dataset = write_vector(xdmf_group.get(), name, H5T_STD_I32LE, H5T_NATIVE_INT32, index.data(), count, h5_path,
                                "/xdmf/" + name);
  write_string_attribute(dataset.get(), "description", "point connectivity 0..N-1 for result.xdmf", h5_path);
  polyvertex_written.insert(count);
}

std::string ResultWriter::Impl::xdmf_frame(std::size_t index, double time,
                                           std::span<const ParticleStore* const> sets) const {
  const std::string frame_name = frame_group_name(index);
  std::string out;
  out += "      <Grid Name=\"frame_" + frame_name + "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
  out += "        <Time Value=\"" + shortest(time) + "\"/>\n";
  for (const ParticleStore* set : sets) {
    const std::size_t n = set->size();
    const FieldRegistry& registry = set->registry();
    const auto x = registry.find("x"), y = registry.find("y");
    if (n == 0 || !x || !y || !registry.info(*x).output || !registry.info(*y).output) continue;
    const std::string dims = std::to_string(n);
    const std::string base = xml_escape(h5_name) + ":/frames/" + frame_name + "/" + xml_escape(set->set_name()) + "/";
    auto item = [&](const std::string& source, const char* number_type, int precision) {
      return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + number_type + "\" Precision=\"" +
             std::to_string(precision) + "\" Format=\"HDF\">" + source + "</DataItem>";
    };
    auto attribute = [&](const std::string& name) {
      return "          <Attribute Name=\"" + xml_escape(name) + "\" AttributeType=\"Scalar\" Center=\"Node\">\n" +
             "            " + item(base + xml_escape(name), name == "id" ? "Int" : "Float", 8) + "\n" +
             "          </Attribute>\n";
    };
    out += "        <Grid Name=\"" + xml_escape(set->set_name()) + "\" GridType=\"Uniform\">\n";
    // Explicit 0..N-1 connectivity: the Xdmf3 reader makes no vertex cells without it.
    out += "          <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + dims + "\" NodesPerElement=\"1\">\n";
    out += "            " + item(xml_escape(h5_name) + ":/xdmf/polyvertex_" + dims, "Int", 4) + "\n";
    out += "          </Topology>\n";
    out += "          <Geometry GeometryType=\"X_Y\">\n";
    out += "            " + item(base + "x", "Float", 8) + "\n";
    out += "            " + item(base + "y", "Float", 8) + "\n";
    out += "          </Geometry>\n";
    for (const FieldInfo& info : registry.fields())
      if (info.output) out += attribute(info.name);
    out += attribute("id");
    out += "        </Grid>\n";
  }
  out += "      </Grid>\n";
  return out;
}

void ResultWriter::Impl::write_xdmf() const {
  std::string doc;
  doc.reserve(xdmf_frames.size() + 512);
  doc += "<?xml version=\"1.0\" ?>\n";
  doc += "<Xdmf Version=\"3.0\">\n";
  doc += "  <Domain>\n";
  doc += "    <Grid Name=\"" + xml_escape(case_name.empty() ? "sphswe" : case_name) +
         "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  doc += xdmf_frames;
  doc += "    </Grid>\n";
  doc += "  </Domain>\n";
  doc += "</Xdmf>\n";
  write_text_atomically(xdmf_path, doc);
}

}  // namespace sphswe

#include "sphswe/io/result_reader.hpp"

#include <hdf5.h>

#include <stdexcept>
#include <utility>

#include "sphswe/core/error.hpp"

#include "sphswe/io/hdf5_handle.hpp"

namespace sphswe {

namespace {

using Handle = io::Hdf5Handle;

using io::hdf5_error_detail;

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what) {
  const std::string detail = hdf5_error_detail();
  throw InputError("result file '" + file.string() + "': " + what + (detail.empty() ? "" : " (HDF5: " + detail + ")"));
}

hid_t check(hid_t id, const std::filesystem::path& file, const std::string& what) {
  if (id < 0) fail(file, what);
  return id;
}

Handle open_group(hid_t parent, const std::string& name, const std::filesystem::path& file, const std::string& where) {
  return Handle(check(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), file, "no group '" + where + "'"), H5Gclose);
}

std::string read_string_attribute(hid_t object, const char* name, const std::filesystem::path& file,
                                  const std::string& where) {
  const std::string what = "attribute '" + std::string(name) + "' of '" + where + "'";
  Handle attribute(check(H5Aopen(object, name, H5P_DEFAULT), file, "no " + what), H5Aclose);
  Handle type(check(H5Aget_type(attribute.get()), file, "cannot read type of " + what), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) fail(file, what + " is not a string");
  // The file's own type in memory: HDF5 converts neither between character sets nor padding we need.
  Handle memory_type(check(H5Tcopy(type.get()), file, "cannot copy type of " + what), H5Tclose);
  if (H5Tis_variable_str(type.get()) > 0) {  // tolerate variable-length strings from other writers
    char* text = nullptr;
    if (H5Aread(attribute.get(), memory_type.get(), &text) < 0) fail(file, "cannot read " + what);
    std::string value = text ? text : "";
    H5free_memory(text);
    return value;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string value(size, '\0');
  if (H5Aread(attribute.get(), memory_type.get(), value.data()) < 0) fail(file, "cannot read " + what);
  value.resize(value.find('\0') == std::string::npos ? size : value.find('\0'));
  return value;
}

template <typename T>
T read_scalar_attribute(hid_t object, const char* name, hid_t memory_type, const std::filesystem::path& file,
                        const std::string& where) {
  const std::string what = "attribute '" + std::string(name) + "' of '" + where + "'";
  Handle attribute(check(H5Aopen(object, name, H5P_DEFAULT), file, "no " + what), H5Aclose);
  Handle space(check(H5Aget_space(attribute.get()), file, "cannot read space of " + what), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) fail(file, what + " is not a scalar");
  T value{};
  if (H5Aread(attribute.get(), memory_type, &value) < 0) fail(file, "cannot read " + what);
  return value;
}

template <typename T>
std::vector<T> read_vector(hid_t dataset, hid_t memory_type, const std::filesystem::path& file, const std::string& where) {
  Handle space(check(H5Dget_space(dataset), file, "cannot read space of '" + where + "'"), H5Sclose);
  if (H5Sget_simple_extent_ndims(space.get()) != 1) fail(file, "'" + where + "' is not one-dimensional");
  hsize_t dims[1] = {0};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  std::vector<T> values(static_cast<std::size_t>(dims[0]));
  if (!values.empty() && H5Dread(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    fail(file, "cannot read '" + where + "'");
  return values;
}

// Member names of a group, in creation order when the group tracks it, else by name.
std::vector<std::string> link_names(hid_t group, const std::filesystem::path& file, const std::string& where) {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  hsize_t position = 0;
  if (H5Literate(group, H5_INDEX_CRT_ORDER, H5_ITER_INC, &position, collect, &names) >= 0) return names;
  H5Eclear2(H5E_DEFAULT);
  names.clear();
  position = 0;
  if (H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &position, collect, &names) < 0)
    fail(file, "cannot list '" + where + "'");
  return names;
}

std::vector<std::string> attribute_names(hid_t object, const std::filesystem::path& file, const std::string& where) {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  hsize_t position = 0;
  if (H5Aiterate2(object, H5_INDEX_CRT_ORDER, H5_ITER_INC, &position, collect, &names) >= 0) return names;
  H5Eclear2(H5E_DEFAULT);
  names.clear();
  position = 0;
  if (H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &position, collect, &names) < 0)
    fail(file, "cannot list attributes of '" + where + "'");
  return names;
}

}  // namespace

const ResultDataset* ResultSet::find(std::string_view dataset_name) const noexcept {
  for (const ResultDataset& d : datasets)
    if (d.name == dataset_name) return &d;
  return nullptr;
}

const ResultSet* ResultFrame::find_set(std::string_view set_name) const noexcept {
  for (const ResultSet& s : sets)
    if (s.name == set_name) return &s;
  return nullptr;
}

struct ResultReader::Impl {
  std::filesystem::path path;
  Handle file;
  std::vector<std::string> frame_names;
};

ResultReader::ResultReader(const std::filesystem::path& h5_file) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.path = h5_file;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (!std::filesystem::is_regular_file(h5_file)) throw InputError("result file '" + h5_file.string() + "' not found");
  Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), s.path, "cannot create a property list"), H5Pclose);
#if H5_VERSION_GE(1, 10, 7)
  // Read-only, so no lock: a file whose run is still going can be read (up to its last flush).
  H5Pset_file_locking(fapl.get(), false, true);
#endif
  s.file = Handle(H5Fopen(h5_file.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (!s.file.valid()) fail(s.path, "cannot open (not an HDF5 file?)");
  Handle frames = open_group(s.file.get(), "frames", s.path, "/frames");
  s.frame_names = link_names(frames.get(), s.path, "/frames");
}

ResultReader::~ResultReader() = default;
ResultReader::ResultReader(ResultReader&&) noexcept = default;
ResultReader& ResultReader::operator=(ResultReader&&) noexcept = default;

const std::filesystem::path& ResultReader::path() const noexcept { return impl_->path; }

std::int64_t ResultReader::format_version() const {
  return read_scalar_attribute<std::int64_t>(impl_->file.get(), "format_version", H5T_NATIVE_INT64, impl_->path, "/");
}

std::string ResultReader::case_name() const {
  return read_string_attribute(impl_->file.get(), "case", impl_->path, "/");
}

std::vector<std::pair<std::string, std::string>> ResultReader::parameters() const {
  Handle group = open_group(impl_->file.get(), "parameters", impl_->path, "/parameters");
  std::vector<std::pair<std::string, std::string>> result;
  for (const std::string& name : attribute_names(group.get(), impl_->path, "/parameters"))
    if (name != "resolved_toml")
      result.emplace_back(name, read_string_attribute(group.get(), name.c_str(), impl_->path, "/parameters"));
  return result;
}

std::optional<std::string> ResultReader::parameter(std::string_view key) const {
  Handle group = open_group(impl_->file.get(), "parameters", impl_->path, "/parameters");
  const std::string name(key);
  if (name == "resolved_toml" || H5Aexists(group.get(), name.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return std::nullopt;
  }
  return read_string_attribute(group.get(), name.c_str(), impl_->path, "/parameters");
}

std::string ResultReader::resolved_toml() const {
  Handle group = open_group(impl_->file.get(), "parameters", impl_->path, "/parameters");
  return read_string_attribute(group.get(), "resolved_toml", impl_->path, "/parameters");
}

std::size_t ResultReader::frame_count() const noexcept { return impl_->frame_names.size(); }
const std::vector<std::string>& ResultReader::frame_names() const noexcept { return impl_->frame_names; }

ResultFrame ResultReader::frame_header(std::size_t index) const {
  if (index >= impl_->frame_names.size())
    throw std::out_of_range("result file '" + impl_->path.string() + "': no frame " + std::to_string(index));
  ResultFrame frame;
  frame.index = index;
  frame.name = impl_->frame_names[index];
  const std::string where = "/frames/" + frame.name;
  Handle group = open_group(impl_->file.get(), where, impl_->path, where);
  frame.time = read_scalar_attribute<double>(group.get(), "time", H5T_NATIVE_DOUBLE, impl_->path, where);
  frame.step = read_scalar_attribute<std::int64_t>(group.get(), "step", H5T_NATIVE_INT64, impl_->path, where);
  return frame;
}

ResultFrame ResultReader::read_frame(std::size_t index) const {
  ResultFrame frame = frame_header(index);
  const std::filesystem::path& path = impl_->path;
  const std::string frame_path = "/frames/" + frame.name;
  Handle group = open_group(impl_->file.get(), frame_path, path, frame_path);
  for (const std::string& set_name : link_names(group.get(), path, frame_path)) {
    const std::string set_path = frame_path + "/" + set_name;
    Handle set_group = open_group(group.get(), set_name, path, set_path);
    ResultSet set;
    set.name = set_name;
    set.count = read_scalar_attribute<std::int64_t>(set_group.get(), "count", H5T_NATIVE_INT64, path, set_path);
    for (const std::string& name : link_names(set_group.get(), path, set_path)) {
      const std::string where = set_path + "/" + name;
      Handle dataset(check(H5Dopen2(set_group.get(), name.c_str(), H5P_DEFAULT), path, "cannot open '" + where + "'"),
                     H5Dclose);
      std::string units = read_string_attribute(dataset.get(), "units", path, where);
      std::string description = read_string_attribute(dataset.get(), "description", path, where);
      if (name == "id") {
        set.ids = read_vector<ParticleId>(dataset.get(), H5T_NATIVE_UINT64, path, where);
        set.id_units = std::move(units);
        set.id_description = std::move(description);
      } else {
        set.datasets.push_back({name, std::move(units), std::move(description),
                                read_vector<double>(dataset.get(), H5T_NATIVE_DOUBLE, path, where)});
      }
    }
    frame.sets.push_back(std::move(set));
  }
  return frame;
}

}  // namespace sphswe

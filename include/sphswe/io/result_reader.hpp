#pragma once
// Reads result.h5 files written by ResultWriter (layout: sphswe/io/result_writer.hpp), for
// tests and tools. Whole datasets are read into memory; a frame at a time.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sphswe/core/particle_store.hpp"

namespace sphswe {

struct ResultDataset {
  std::string name, units, description;
  std::vector<double> values;
};

struct ResultSet {
  std::string name;              ///< "particles2d", ...
  std::int64_t count = 0;        ///< the group's count attribute
  std::vector<ParticleId> ids;   ///< the id dataset
  std::string id_units, id_description;
  std::vector<ResultDataset> datasets;  ///< every other dataset, in the order written (registry order)

  const ResultDataset* find(std::string_view dataset_name) const noexcept;
};

struct ResultFrame {
  std::size_t index = 0;
  std::string name;  ///< "000003"
  double time = 0;
  std::int64_t step = 0;
  std::vector<ResultSet> sets;  ///< in the order written

  const ResultSet* find_set(std::string_view set_name) const noexcept;
};

class ResultReader {
 public:
  /// Opens read-only. Throws InputError naming the file if it is missing or not a result file.
  explicit ResultReader(const std::filesystem::path& h5_file);
  ~ResultReader();
  ResultReader(ResultReader&&) noexcept;
  ResultReader& operator=(ResultReader&&) noexcept;
  ResultReader(const ResultReader&) = delete;
  ResultReader& operator=(const ResultReader&) = delete;

  const std::filesystem::path& path() const noexcept;
  std::int64_t format_version() const;
  std::string case_name() const;

  /// Resolved case keys and values from /parameters, in the order written (resolved_toml excluded).
  std::vector<std::pair<std::string, std::string>> parameters() const;
  std::optional<std::string> parameter(std::string_view key) const;
  std::string resolved_toml() const;

  std::size_t frame_count() const noexcept;
  /// Group names under /frames, in frame order ("000000", "000001", ...).
  const std::vector<std::string>& frame_names() const noexcept;
  /// A frame's time and step without its data (sets left empty).
  ResultFrame frame_header(std::size_t index) const;
  /// A frame with every set and dataset. Throws std::out_of_range for a bad index.
  ResultFrame read_frame(std::size_t index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sphswe

#pragma once
// Writes a run's results: <out_dir>/result.h5 (all data) and <out_dir>/result.xdmf (a
// description of it that ParaView and VisIt open as a time series of point clouds).
//
// result.h5 layout
// ----------------
//   /                       attributes: format = "sphswe-result", format_version = 1 (int64),
//                           sphswe_version (string), case (string: the case name)
//   /parameters             group; one string attribute per resolved case key, named by the
//                           key ("time.end" = "20"), plus resolved_toml (string): the whole
//                           resolved case file
//   /frames/NNNNNN          one group per output frame; NNNNNN = frame index, 6 digits,
//                           zero-padded, from 000000; attributes: time (double, s),
//                           step (int64)
//   /frames/NNNNNN/<set>    one group per particle set, named by ParticleStore::set_name()
//                           ("particles1d", "particles2d"); attribute count (int64, particles)
//     <field>               1-D double dataset of length count, one per registered field
//                           with output == true, named by the field ("x", "d", "Q", ...)
//     id                    1-D int64 dataset: the particles' stable ids
//                           every dataset has string attributes units and description
//   /xdmf/polyvertex_N      1-D int32 dataset 0, 1, ..., N-1: the point connectivity that
//                           result.xdmf references for sets of N particles (written once per
//                           distinct N; a helper for viewers, not simulation data)
//
// Every set passed to write_frame() gets its group in every frame, even with 0 particles
// (count 0, empty datasets), so all frames have the same structure. Strings are fixed-length
// ASCII/UTF-8, null-padded. Datasets are contiguous and uncompressed. The file is written in
// the HDF5 1.8 format (readable by HDF5 >= 1.8), which also allows attributes over 64 KiB.
// The file is flushed after every frame, so a run that dies keeps the frames written so far.
// It is opened without an HDF5 file lock, so viewers and ResultReader can open it while the
// run goes on (they see the frames up to the last flush).
//
// result.xdmf
// -----------
// XDMF 3: a temporal collection with one spatial collection per frame (<Time Value=...>),
// holding one Polyvertex grid per set that has particles and output fields x and y
// (geometry X_Y from those datasets) with one node-centred scalar attribute per output field
// plus id. It is rewritten completely (via result.xdmf.tmp and a rename) after every frame,
// so it is always a valid document listing the frames in result.h5.
//
// Not thread-safe: use one writer from one thread. HDF5 errors are reported as
// std::runtime_error (HDF5's automatic error printing is switched off).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "sphswe/core/particle_store.hpp"

namespace sphswe {

class ResultWriter {
 public:
  /// Creates `out_dir` (with parents) and result.h5 in it, truncating an old one, and
  /// writes /parameters. Throws std::runtime_error naming the path it could not create.
  ResultWriter(const std::filesystem::path& out_dir, std::string case_name,
               const std::vector<std::pair<std::string, std::string>>& parameters,
               const std::string& resolved_toml);
  ~ResultWriter();
  ResultWriter(ResultWriter&&) noexcept;
  ResultWriter& operator=(ResultWriter&&) noexcept;
  ResultWriter(const ResultWriter&) = delete;
  ResultWriter& operator=(const ResultWriter&) = delete;

  /// Appends frame number frame_count(), flushes result.h5 and rewrites result.xdmf.
  /// Set names must be distinct and no set may have an output field named "id".
  void write_frame(double time, std::int64_t step, std::span<const ParticleStore* const> sets);
  /// Closes result.h5; idempotent. write_frame() afterwards throws std::logic_error.
  void close();

  bool is_open() const noexcept;
  std::size_t frame_count() const noexcept;
  const std::filesystem::path& h5_path() const noexcept;
  const std::filesystem::path& xdmf_path() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// "000042": the name of frame 42's group under /frames.
std::string frame_group_name(std::size_t frame_index);

}  // namespace sphswe

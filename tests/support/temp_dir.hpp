#pragma once
// A fresh folder under the system temp directory (named by a prefix, the process and a
// counter), removed with everything in it when it goes out of scope, unless
// SPHSWE_KEEP_TEST_OUTPUT is set (to anything but 0) for a look at what a test wrote.
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace sphswe::testing {

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& prefix) {
    static std::atomic<int> counter{0};
    path = std::filesystem::temp_directory_path() /
           (prefix + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    const char* keep = std::getenv("SPHSWE_KEEP_TEST_OUTPUT");
    if (keep && *keep && std::string(keep) != "0") return;
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const std::filesystem::path file = path / name;
    std::ofstream(file) << text;
    return file;
  }
};

}  // namespace sphswe::testing

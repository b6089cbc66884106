// A temporary folder of a process's own, for the tests and the fuzz targets:
// runs side by side (two builds, ctest -j, fuzzers) never share files, and
// the folder goes when the process ends.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <utility>

namespace mstep::test {

// `parent`/`prefix`PID, made on the first call (a process has one: later
// calls return it whatever they ask) and removed at exit.
inline const std::string& OwnTempDir(const std::string& parent, const std::string& prefix) {
  struct OwnDir {
    std::string path;
    explicit OwnDir(std::string p) : path(std::move(p)) {
      std::filesystem::create_directories(path);
    }
    ~OwnDir() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const OwnDir dir(parent + "/" + prefix + std::to_string(::getpid()));
  return dir.path;
}

}  // namespace mstep::test

// Shared by the fuzz targets: the input as a file, and what counts as a bug.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "../tests/temp_dir.h"
#include "mstep/config.h"

namespace mstep::fuzz {

// A folder of this process's own for the input files, removed when it ends.
inline const std::string& Dir() {
  return test::OwnTempDir(std::filesystem::temp_directory_path().string(), "mstep-fuzz-");
}

inline std::string WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = Dir() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

// An input is either loaded or refused with mstep::Error, whose message is
// one line naming the file; anything else (another exception, a crash, a
// sanitizer report, a hang) is a bug.
template <class F>
void ExpectLoadsOrError(const std::string& path, F load) {
  try {
    load();
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find('\n') != std::string::npos || what.empty()) {
      std::fprintf(stderr, "error message not one line: %s\n", what.c_str());
      std::abort();
    }
    (void)path;
  }
}

}  // namespace mstep::fuzz

// `mstep paper`: the paper's Sec. IV experiments, run and reported.
#pragma once

#include <string>

namespace mstep {

struct PaperOptions {
  bool video = true;   // render each experiment (MP4 and key-frame strip)
  bool sweeps = true;  // force sweeps: step length against force, limits per direction
};

// Runs every experiment into DIR/<name>/ and writes DIR/report.md.
int RunPaper(const std::string& dir, const PaperOptions& options);

}  // namespace mstep

// `mstep render`: a run as an MP4 with overlays, key frames and a strip.
#pragma once

#include <string>

#include "mstep/config.h"
#include "mstep/simulation.h"

namespace mstep {

struct RenderOptions {
  int width = 960;
  int height = 540;
  int fps = 30;
  int keyframes = 6;
};

// The options' ranges, for the command line's checks and CheckRenderOptions.
struct RenderRange {
  const char* key;
  int lo, hi;
  const char* unit;
};
inline constexpr RenderRange kRenderWidth{"width", 64, 1280, " pixels"};
inline constexpr RenderRange kRenderHeight{"height", 64, 720, " pixels"};
inline constexpr RenderRange kRenderFps{"fps", 1, 240, " frames a second"};
inline constexpr RenderRange kRenderKeyframes{"keyframes", 1, 20, ""};

// Each option within its range, or an error naming it.
void CheckRenderOptions(const RenderOptions& options);

// Runs the scenario, writing DIR/{video.mp4, keyframe_N.png, strip.png}
// besides the run's usual outputs. Returns the number of video frames.
int RenderScenario(const Scenario& scenario, const std::string& out_dir,
                   const RenderOptions& options);

// The same for a simulation made by the caller (its own gains, a log kept in
// memory), from its start; `summary`, if given, is set to the run's.
int RenderRun(Simulation& sim, const std::string& out_dir, const RenderOptions& options,
              RunSummary* summary);

}  // namespace mstep

// `mstep render`: a run as an MP4 with overlays, key frames and a strip.
#pragma once

#include <string>

#include "mstep/config.h"

namespace mstep {

struct RenderOptions {
  int width = 960;
  int height = 540;
  int fps = 30;
  int keyframes = 6;
};

// Runs the scenario, writing DIR/{video.mp4, keyframe_N.png, strip.png}
// besides the run's usual outputs. Returns the number of video frames.
int RenderScenario(const Scenario& scenario, const std::string& out_dir,
                   const RenderOptions& options);

}  // namespace mstep

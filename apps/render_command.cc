#include "render_command.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>

#include "commands.h"
#include "mstep/render.h"
#include "mstep/simulation.h"

namespace mstep {

namespace {
// Halves an RGB frame (2×2 box filter), for the strip.
std::vector<unsigned char> Half(const std::vector<unsigned char>& rgb, int w, int h) {
  const int hw = w / 2, hh = h / 2;
  std::vector<unsigned char> out(3 * hw * hh);
  for (int y = 0; y < hh; ++y)
    for (int x = 0; x < hw; ++x)
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) sum += rgb[3 * ((2 * y + dy) * w + 2 * x + dx) + c];
        out[3 * (y * hw + x) + c] = static_cast<unsigned char>(sum / 4);
      }
  return out;
}
}  // namespace

int RenderScenario(const Scenario& scenario, const std::string& out_dir, const RenderOptions& o) {
  std::string reason;
  if (!EnsureDisplay(&reason)) throw Error("render: " + reason);
  Simulation sim(scenario);
  Renderer renderer(sim.m(), o.width, o.height, false);
  const int w = renderer.width(), h = renderer.height();
  VideoWriter video(out_dir + "/video.mp4", w, h, o.fps);
  WriteScenarioFiles(sim, out_dir);  // what ran, as every run folder has it
  sim.OpenLog(out_dir + "/log.csv");

  // Key frames: evenly spread from just before the first perturbation to the end.
  double first = scenario.sim_time;
  for (const Push& p : scenario.pushes) first = std::min(first, p.time);
  for (const Box& b : scenario.boxes) first = std::min(first, b.time);
  if (first >= scenario.sim_time) first = 0;
  const double start = std::max(0.0, first - 0.2);
  std::vector<double> key_times;
  for (int k = 0; k < o.keyframes; ++k)
    key_times.push_back(start + (scenario.sim_time - start) * k / std::max(1, o.keyframes - 1) -
                        (k == o.keyframes - 1 ? 0.01 : 0.0));
  std::vector<std::vector<unsigned char>> keys;

  const double frame_dt = 1.0 / o.fps;
  double next_frame = 0;
  std::size_t next_key = 0;
  while (sim.d()->time < scenario.sim_time - 1e-9) {
    if (sim.d()->time >= next_frame - 1e-9) {
      renderer.FollowRobot(sim);
      const auto& rgb = renderer.Capture(sim, StatusText(sim));
      video.Write(rgb);
      next_frame += frame_dt;
      while (next_key < key_times.size() && sim.d()->time >= key_times[next_key] - 1e-9) {
        WritePng(fmt::format("{}/keyframe_{}.png", out_dir, next_key + 1), rgb, w, h);
        keys.push_back(Half(rgb, w, h));
        ++next_key;
      }
    }
    sim.Step();
  }
  sim.CloseLog();
  WriteRunOutputs(sim.Summary(), sim.robot(), out_dir);

  // The strip: key frames side by side, at half size.
  if (!keys.empty()) {
    const int hw = w / 2, hh = h / 2, n = static_cast<int>(keys.size());
    std::vector<unsigned char> strip(3 * hw * n * hh);
    for (int k = 0; k < n; ++k)
      for (int y = 0; y < hh; ++y)
        std::copy(keys[k].begin() + 3 * y * hw, keys[k].begin() + 3 * (y + 1) * hw,
                  strip.begin() + 3 * (y * hw * n + k * hw));
    WritePng(out_dir + "/strip.png", strip, hw * n, hh);
  }
  return video.frames();
}

}  // namespace mstep

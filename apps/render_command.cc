#include "render_command.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <utility>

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

void CheckRenderOptions(const RenderOptions& o) {
  for (auto [r, v] : {std::pair{kRenderWidth, o.width},
                      {kRenderHeight, o.height},
                      {kRenderFps, o.fps},
                      {kRenderKeyframes, o.keyframes}})
    if (v < r.lo || v > r.hi)
      throw Error(
          fmt::format("render: {}: expected {} to {}{}, got {}", r.key, r.lo, r.hi, r.unit, v));
}

int RenderScenario(const Scenario& scenario, const std::string& out_dir, const RenderOptions& o) {
  Simulation sim(scenario);
  return RenderRun(sim, out_dir, o, nullptr);
}

int RenderRun(Simulation& sim, const std::string& out_dir, const RenderOptions& o,
              RunSummary* result) {
  CheckRenderOptions(o);
  // One render at a time in a process: the display, GLFW and the Xvfb it
  // may start are the process's (Python may call this from several threads).
  static std::mutex one_at_a_time;
  const std::lock_guard<std::mutex> lock(one_at_a_time);
  const Scenario& scenario = sim.scenario();
  MakeFolder(out_dir);
  std::string reason;
  if (!EnsureDisplay(&reason)) throw Error("render: " + reason);
  Renderer renderer(sim.m(), o.width, o.height, false);
  renderer.FrameRobot(sim.robot());
  const int w = renderer.width(), h = renderer.height();
  VideoWriter video(out_dir + "/video.mp4", w, h, o.fps);
  WriteScenarioFiles(sim, out_dir);  // what ran, as every run folder has it
  sim.OpenLog(out_dir + "/log.csv");

  // Key frames: video frames evenly spread from just before the first
  // perturbation to the last frame.
  const double frame_dt = 1.0 / o.fps;
  const long frames = std::max(1L, std::lround(std::ceil(scenario.sim_time * o.fps - 1e-6)));
  const double last_frame = (frames - 1) * frame_dt;
  double first = scenario.sim_time;
  for (const Push& p : scenario.pushes) first = std::min(first, p.time);
  for (const Box& b : scenario.boxes) first = std::min(first, b.time);
  if (first >= scenario.sim_time) first = 0;
  const double start = std::min(std::max(0.0, first - 0.2), last_frame);
  std::vector<double> key_times;
  for (int k = 0; k < o.keyframes; ++k)
    key_times.push_back(o.keyframes == 1 ? last_frame
                                         : start + (last_frame - start) * k / (o.keyframes - 1));
  std::vector<std::vector<unsigned char>> keys;

  // The run is Simulation::Run's: it ends where that ends (0.5 s after a
  // fall, or at once when the simulation goes unstable), and at
  // max_wall_time, which counts the rendering too. Its wall_time is the
  // simulation's alone, as mstep run measures it.
  const auto began = std::chrono::steady_clock::now();
  double simulating = 0;
  bool timed_out = false;
  long frame = 0;
  std::size_t next_key = 0;
  auto capture = [&] {
    renderer.FollowRobot(sim);
    return renderer.Capture(sim, StatusText(sim));
  };
  auto write_keys = [&](const std::vector<unsigned char>& rgb, bool all) {
    while (next_key < key_times.size() && (all || sim.d()->time >= key_times[next_key] - 1e-9)) {
      WritePng(fmt::format("{}/keyframe_{}.png", out_dir, next_key + 1), rgb, w, h);
      keys.push_back(Half(rgb, w, h));
      ++next_key;
      if (all) break;  // a run ended early: its last frame once, not again for every key
    }
  };
  for (long tick = 0; sim.d()->time < scenario.sim_time - 1e-9; ++tick) {
    if (frame < frames && sim.d()->time >= frame * frame_dt - 1e-9) {
      const auto& rgb = capture();
      video.Write(rgb);
      write_keys(rgb, false);
      ++frame;
    }
    const auto step = std::chrono::steady_clock::now();
    sim.Step();
    simulating += std::chrono::duration<double>(std::chrono::steady_clock::now() - step).count();
    if (sim.RunOver()) break;
    if (tick % 256 == 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count() >
            scenario.options.max_wall_time) {
      timed_out = true;
      break;
    }
  }
  // The last frame where the loop ended before reaching it (a fall, the wall
  // clock, or a sim_time within a tick of a frame's time).
  if (next_key < key_times.size() && !sim.unstable()) write_keys(capture(), true);
  sim.CloseLog();
  video.Close();
  RunSummary summary = sim.Summary();
  summary.wall_time = simulating;
  summary.timed_out = timed_out;
  WriteRunOutputs(summary, sim.robot(), out_dir);
  if (result) *result = summary;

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

// Rendering a run with MuJoCo's own mjv/mjr: the scene, the controller's
// quantities drawn in it (support polygon, CoPs, indicators, s_des, s_proj,
// the push), offscreen frames for video, and a window for the viewer.
#pragma once

#include <GLFW/glfw3.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <string>
#include <vector>

#include "mstep/simulation.h"

namespace mstep {

// Adds the controller's quantities to a scene as marker geoms.
void AddDecorations(const Simulation& sim, mjvScene* scn);

// One line of text per item, for the overlay: phase, steps, push, time.
std::string StatusText(const Simulation& sim);

// Makes sure an X display exists (starting Xvfb if DISPLAY is unset), so
// OpenGL works on a server. Returns false with a reason if it cannot;
// `virtual_screen`, if given, is set to whether it started Xvfb.
bool EnsureDisplay(std::string* reason, bool* virtual_screen = nullptr);

// An OpenGL context (a GLFW window, hidden when offscreen) with MuJoCo's
// scene and rendering context for one model.
class Renderer {
 public:
  Renderer(const mjModel* m, int width, int height, bool visible, const char* title = "mstep");
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // The camera's distance and height for the robot's size.
  void FrameRobot(const RobotModel& robot);
  // Camera looking at the robot's CoM from the side and front.
  void FollowRobot(const Simulation& sim);
  // Renders the simulation with decorations and the overlay text.
  void Draw(Simulation& sim, const std::string& overlay);
  // Renders offscreen and returns the frame, top row first, RGB.
  const std::vector<unsigned char>& Capture(Simulation& sim, const std::string& overlay);

  GLFWwindow* window() const { return window_; }
  mjvCamera& camera() { return cam_; }
  mjvOption& option() { return opt_; }
  mjvScene& scene() { return scn_; }
  mjvPerturb& perturb() { return pert_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void Free();  // the scene, the rendering context and the window

  const mjModel* m_;
  int width_, height_;
  bool visible_;
  double look_height_ = 0.75;  // the view's centre above the floor (m)
  GLFWwindow* window_ = nullptr;
  mjvCamera cam_;
  mjvOption opt_;
  mjvScene scn_;
  mjrContext con_;
  mjvPerturb pert_;
  std::vector<unsigned char> rgb_, flipped_;
};

// A word for /bin/sh: the text in single quotes, a quote in it escaped.
std::string ShellQuote(const std::string& text);

// ffmpeg writing one file from what is written to its standard input; its
// messages are kept, and Close() (or a write it stopped reading) throws with
// the first of them if it failed.
class FfmpegPipe {
 public:
  FfmpegPipe(const std::string& args, const std::string& path);
  ~FfmpegPipe();
  FfmpegPipe(const FfmpegPipe&) = delete;
  FfmpegPipe& operator=(const FfmpegPipe&) = delete;
  void Write(const std::vector<unsigned char>& bytes);
  void Close();

 private:
  std::string path_, log_;
  std::FILE* pipe_ = nullptr;
};

// Writes frames to an MP4 through ffmpeg; Close() finishes the file.
class VideoWriter {
 public:
  VideoWriter(const std::string& path, int width, int height, int fps);
  void Write(const std::vector<unsigned char>& rgb);
  void Close() { pipe_.Close(); }
  int frames() const { return frames_; }

 private:
  FfmpegPipe pipe_;
  int width_, height_, frames_ = 0;
};

// Writes one RGB frame as a PNG (through ffmpeg).
void WritePng(const std::string& path, const std::vector<unsigned char>& rgb, int width,
              int height);

}  // namespace mstep

#include "mstep/render.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace mstep {

namespace {

pid_t g_xvfb = -1;  // the Xvfb this process started, stopped at exit

void AddGeom(mjvScene* scn, int type, const double size[3], const double pos[3],
             const float rgba[4]) {
  if (scn->ngeom >= scn->maxgeom) return;
  mjvGeom* g = scn->geoms + scn->ngeom++;
  const double mat[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  mjv_initGeom(g, type, size, pos, mat, rgba);
  g->category = mjCAT_DECOR;
}

void AddPoint(mjvScene* scn, const Eigen::Vector2d& p, double z, double r, const float rgba[4]) {
  const double size[3] = {r, r, r};
  const double pos[3] = {p.x(), p.y(), z};
  AddGeom(scn, mjGEOM_SPHERE, size, pos, rgba);
}

void AddSegment(mjvScene* scn, int type, double width, const Eigen::Vector3d& a,
                const Eigen::Vector3d& b, const float rgba[4]) {
  if (scn->ngeom >= scn->maxgeom) return;
  mjvGeom* g = scn->geoms + scn->ngeom;
  const double zero[3] = {0, 0, 0};
  const double mat[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  mjv_initGeom(g, type, zero, zero, mat, rgba);
  const double from[3] = {a.x(), a.y(), a.z()}, to[3] = {b.x(), b.y(), b.z()};
  mjv_connector(g, type, width, from, to);
  g->category = mjCAT_DECOR;
  ++scn->ngeom;
}

constexpr float kPolygon[4] = {1.0f, 1.0f, 1.0f, 0.9f};
constexpr float kCop[4] = {0.9f, 0.1f, 0.1f, 1.0f};
constexpr float kTrigger[4] = {1.0f, 0.55f, 0.0f, 1.0f};
constexpr float kLift[4] = {1.0f, 0.95f, 0.1f, 1.0f};
constexpr float kTarget[4] = {0.85f, 0.2f, 0.85f, 1.0f};
constexpr float kSdes[4] = {0.1f, 0.85f, 0.2f, 1.0f};
constexpr float kSproj[4] = {0.1f, 0.8f, 0.9f, 1.0f};
constexpr float kPush[4] = {0.95f, 0.2f, 0.1f, 1.0f};

}  // namespace

void AddDecorations(const Simulation& sim, mjvScene* scn) {
  const ControllerTelemetry& t = sim.controller().telemetry();
  const double z = 0.003;
  const SupportPolygon& poly = t.polygon;
  for (int i = 0; i < poly.size; ++i) {
    const Eigen::Vector2d a = poly.vertices[i], b = poly.vertices[(i + 1) % poly.size];
    AddSegment(scn, mjGEOM_CAPSULE, 0.004, {a.x(), a.y(), z}, {b.x(), b.y(), z}, kPolygon);
  }
  AddPoint(scn, sim.cop(), z, 0.015, kCop);
  AddPoint(scn, t.p_trigger, z, 0.012, kTrigger);
  AddPoint(scn, t.p_lift, z, 0.012, kLift);
  AddPoint(scn, t.p_target, z, 0.012, kTarget);
  if (t.has_step_target) AddPoint(scn, t.s_des, z, 0.02, kSdes);
  const Phase ph = t.phase;
  if (ph == Phase::kLifting || ph == Phase::kLanding) {
    const double size[3] = {0.02, 0.02, 0.02};
    AddGeom(scn, mjGEOM_SPHERE, size, t.s_proj.data(), kSproj);
  }
  const Eigen::Vector3d f = sim.push_force();
  if (f.norm() > 1e-6) {
    const mjData* d = sim.d();
    const int trunk = sim.robot().trunk;
    const Eigen::Vector3d at(d->xipos[3 * trunk], d->xipos[3 * trunk + 1], d->xipos[3 * trunk + 2]);
    AddSegment(scn, mjGEOM_ARROW, 0.02, at - f / 200.0, at, kPush);
  }
}

std::string StatusText(const Simulation& sim) {
  const ControllerTelemetry& t = sim.controller().telemetry();
  const Eigen::Vector3d f = sim.push_force();
  std::string s = fmt::format("time {:.2f} s\nphase {}", sim.d()->time, PhaseName(t.phase));
  if (t.phase != Phase::kBalance) s += fmt::format(" ({} swing)", SideName(t.swing));
  s += fmt::format("\nsteps {}", sim.controller().steps().size());
  if (f.norm() > 1e-6)
    s += fmt::format("\npush {:.0f} N at {:.0f} deg", f.norm(),
                     std::atan2(f.y(), f.x()) * 180 / M_PI);
  if (sim.fallen()) s += "\nFELL";
  return s;
}

bool EnsureDisplay(std::string* reason, bool* virtual_screen) {
  if (virtual_screen) *virtual_screen = false;
  const char* display = std::getenv("DISPLAY");
  if (display && *display) return true;
  // Xvfb picks a free display itself and tells us which (-displayfd), so two
  // processes starting one at once never share or race for a number.
  int fds[2];
  if (pipe(fds) == 0) {
    const std::string fd = std::to_string(fds[1]);  // before fork: the child only execs
    const pid_t pid = fork();
    if (pid == 0) {
      close(fds[0]);
      // Detached from our output, so nobody waits on Xvfb's pipes.
      const int null = open("/dev/null", O_RDWR);
      if (null >= 0) {
        dup2(null, 0);
        dup2(null, 1);
        dup2(null, 2);
      }
      execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1920x1080x24",
             "-nolisten", "tcp", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    std::string number;
    if (pid > 0) {
      pollfd p{fds[0], POLLIN, 0};
      char c = 0;
      // Xvfb writes the number and a newline once it is ready (within 10 s).
      while (poll(&p, 1, 10000) > 0 && read(fds[0], &c, 1) == 1 && c != '\n') number += c;
    }
    close(fds[0]);
    int status = 0;
    if (pid > 0 && !number.empty() && waitpid(pid, &status, WNOHANG) == 0) {
      setenv("DISPLAY", (":" + number).c_str(), 1);
      g_xvfb = pid;
      if (virtual_screen) *virtual_screen = true;
      std::atexit([] {
        if (g_xvfb > 0) kill(g_xvfb, SIGTERM);
      });
      return true;
    }
    if (pid > 0) kill(pid, SIGTERM);
  }
  *reason = "no display: set DISPLAY, or install Xvfb (scripts/setup.sh does)";
  return false;
}

Renderer::Renderer(const mjModel* m, int width, int height, bool visible, const char* title)
    : m_(m), width_(width), height_(height), visible_(visible) {
  if (!glfwInit()) {
    const char* display = std::getenv("DISPLAY");
    if (display && *display && g_xvfb <= 0)
      throw Error(fmt::format(
          "render: cannot open the display DISPLAY={}; unset DISPLAY to draw on a virtual screen",
          display));
    throw Error("render: cannot initialise GLFW (is there a display?)");
  }
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_DOUBLEBUFFER, visible ? GLFW_TRUE : GLFW_FALSE);
  window_ = glfwCreateWindow(width, height, title, nullptr, nullptr);
  if (!window_) throw Error("render: cannot create an OpenGL window");
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(visible ? 1 : 0);
  mjv_defaultCamera(&cam_);
  mjv_defaultOption(&opt_);
  mjv_defaultScene(&scn_);
  mjv_defaultPerturb(&pert_);
  mjr_defaultContext(&con_);
  mjv_makeScene(m, &scn_, 2000);
  mjr_makeContext(m, &con_, mjFONTSCALE_150);
  if (!visible) {
    mjr_setBuffer(mjFB_OFFSCREEN, &con_);
    if (con_.currentBuffer != mjFB_OFFSCREEN) {
      Free();
      throw Error("render: no offscreen buffer (raise <visual><global offwidth/offheight>)");
    }
    // The model's <visual><global offwidth/offheight> (640×480 unless it says)
    // is only a default: the frame asked for is made.
    if (width_ > con_.offWidth || height_ > con_.offHeight) {
      mjr_resizeOffscreen(std::max(width_, con_.offWidth), std::max(height_, con_.offHeight),
                          &con_);
      mjr_setBuffer(mjFB_OFFSCREEN, &con_);
    }
    if (con_.offWidth < width_ || con_.offHeight < height_) {
      const std::string what =
          fmt::format("render: no offscreen buffer of {}×{} (the largest made: {}×{})", width_,
                      height_, con_.offWidth, con_.offHeight);
      Free();  // the destructor does not run for a constructor that throws
      throw Error(what);
    }
  }
  cam_.type = mjCAMERA_FREE;
  cam_.distance = 3.2;
  cam_.azimuth = 120;
  cam_.elevation = -15;
  rgb_.resize(3 * width_ * height_);
  flipped_.resize(rgb_.size());
}

Renderer::~Renderer() { Free(); }

void Renderer::Free() {
  mjv_freeScene(&scn_);
  mjr_freeContext(&con_);
  if (window_) glfwDestroyWindow(window_);
  window_ = nullptr;
}

void Renderer::FrameRobot(const RobotModel& robot) {
  // humanoid56 (its CoM 0.87 m up) seen from 3.2 m, the view's centre 0.75 m
  // up; a robot of another size from as far in its own size.
  cam_.distance = 3.68 * robot.standing_com_height;
  look_height_ = 0.86 * robot.standing_com_height;
}

void Renderer::FollowRobot(const Simulation& sim) {
  const Eigen::Vector3d& com = sim.state().com;
  cam_.lookat[0] = com.x();
  cam_.lookat[1] = com.y();
  cam_.lookat[2] = look_height_;
}

void Renderer::Draw(Simulation& sim, const std::string& overlay) {
  glfwMakeContextCurrent(window_);
  int w = width_, h = height_;
  if (visible_) glfwGetFramebufferSize(window_, &w, &h);
  const mjrRect viewport = {0, 0, w, h};
  mjv_updateScene(m_, sim.d(), &opt_, &pert_, &cam_, mjCAT_ALL, &scn_);
  AddDecorations(sim, &scn_);
  mjr_render(viewport, &scn_, &con_);
  if (!overlay.empty())
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, overlay.c_str(), nullptr, &con_);
}

const std::vector<unsigned char>& Renderer::Capture(Simulation& sim, const std::string& overlay) {
  Draw(sim, overlay);
  const mjrRect viewport = {0, 0, width_, height_};
  mjr_readPixels(flipped_.data(), nullptr, viewport, &con_);
  const int row = 3 * width_;
  for (int y = 0; y < height_; ++y)
    std::copy(flipped_.begin() + (height_ - 1 - y) * row, flipped_.begin() + (height_ - y) * row,
              rgb_.begin() + y * row);
  return rgb_;
}

std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

FfmpegPipe::FfmpegPipe(const std::string& args, const std::string& path) : path_(path) {
  char log[] = "/tmp/mstep-ffmpeg-XXXXXX";
  const int fd = mkstemp(log);
  if (fd < 0) throw Error(path + ": cannot make a temporary file for ffmpeg's messages");
  close(fd);
  log_ = log;
  // "file:": the path is a file's, whatever it begins with; not an option
  // ("-x.mp4") nor an image pattern ("%d").
  const std::string cmd = fmt::format("ffmpeg -loglevel error -y {} {} 2>{}", args,
                                      ShellQuote("file:" + path), ShellQuote(log_));
  pipe_ = popen(cmd.c_str(), "w");
  if (!pipe_) {
    std::remove(log_.c_str());
    throw Error(path + ": cannot start ffmpeg");
  }
}

FfmpegPipe::~FfmpegPipe() {
  if (pipe_) pclose(pipe_);
  std::remove(log_.c_str());
}

void FfmpegPipe::Write(const std::vector<unsigned char>& bytes) {
  if (!pipe_) throw Error(path_ + ": ffmpeg has already finished it");
  // A write to an ffmpeg that has stopped fails (EPIPE: the command ignores
  // SIGPIPE) rather than ending the program.
  if (std::fwrite(bytes.data(), 1, bytes.size(), pipe_) == bytes.size()) return;
  Close();  // throws with ffmpeg's message if it failed
  throw Error(path_ + ": ffmpeg stopped reading the frames");
}

void FfmpegPipe::Close() {
  if (!pipe_) return;
  const int status = pclose(pipe_);
  pipe_ = nullptr;
  if (status == 0) return;
  std::ifstream in(log_);
  std::string line;
  std::getline(in, line);
  throw Error(path_ + ": ffmpeg could not write it" + (line.empty() ? "" : ": " + line));
}

VideoWriter::VideoWriter(const std::string& path, int width, int height, int fps)
    : pipe_(fmt::format("-f rawvideo -pix_fmt rgb24 -s {}x{} -r {} -i - -c:v libx264 -pix_fmt "
                        "yuv420p -preset veryfast -crf 23",
                        width, height, fps),
            path),
      width_(width),
      height_(height) {}

void VideoWriter::Write(const std::vector<unsigned char>& rgb) {
  if (rgb.size() != static_cast<std::size_t>(3 * width_ * height_)) return;
  pipe_.Write(rgb);
  ++frames_;
}

void WritePng(const std::string& path, const std::vector<unsigned char>& rgb, int width,
              int height) {
  FfmpegPipe png(
      fmt::format("-f rawvideo -pix_fmt rgb24 -s {}x{} -i - -frames:v 1 -update 1", width, height),
      path);
  png.Write(rgb);
  png.Close();
}

}  // namespace mstep

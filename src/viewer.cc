#include "mstep/viewer.h"

#include <GLFW/glfw3.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "mstep/render.h"

namespace mstep {

ViewerCommand KeyCommand(int key) {
  if (key >= GLFW_KEY_1 && key <= GLFW_KEY_8)
    return {ViewerAction::kPush, 45.0 * (key - GLFW_KEY_1)};
  switch (key) {
    case GLFW_KEY_SPACE:
      return {ViewerAction::kTogglePause};
    case GLFW_KEY_N:
      return {ViewerAction::kSingleStep};
    case GLFW_KEY_LEFT_BRACKET:
      return {ViewerAction::kSlower};
    case GLFW_KEY_RIGHT_BRACKET:
      return {ViewerAction::kFaster};
    case GLFW_KEY_BACKSPACE:
      return {ViewerAction::kReset};
    case GLFW_KEY_S:
      return {ViewerAction::kToggleStepping};
    case GLFW_KEY_C:
      return {ViewerAction::kToggleAvoidance};
    case GLFW_KEY_P:
      return {ViewerAction::kTogglePriority};
    case GLFW_KEY_UP:
      return {ViewerAction::kForceUp};
    case GLFW_KEY_DOWN:
      return {ViewerAction::kForceDown};
    case GLFW_KEY_PAGE_UP:
      return {ViewerAction::kDurationUp};
    case GLFW_KEY_PAGE_DOWN:
      return {ViewerAction::kDurationDown};
    case GLFW_KEY_ESCAPE:
      return {ViewerAction::kQuit};
    default:
      return {};
  }
}

void Apply(const ViewerCommand& c, ViewerSettings* s, Simulation* sim) {
  ControlOptions o = sim->controller().options();
  switch (c.action) {
    case ViewerAction::kNone:
      return;
    case ViewerAction::kPush:
      sim->AddPush(Push{sim->d()->time, s->push_duration, s->push_force, c.heading_deg, "",
                        Eigen::Vector3d::Zero()});
      return;
    case ViewerAction::kTogglePause:
      s->paused = !s->paused;
      return;
    case ViewerAction::kSingleStep:
      s->paused = true;
      s->single_step = true;
      return;
    case ViewerAction::kSlower:
      s->slowdown = std::min(s->slowdown * 2.0, 64.0);
      return;
    case ViewerAction::kFaster:
      s->slowdown = std::max(s->slowdown / 2.0, 1.0);
      return;
    case ViewerAction::kReset:
      sim->Reset();
      sim->SetOptions(o);
      return;
    case ViewerAction::kToggleStepping:
      o.stepping = !o.stepping;
      break;
    case ViewerAction::kToggleAvoidance:
      o.collision_avoidance = !o.collision_avoidance;
      break;
    case ViewerAction::kTogglePriority:
      o.balance_priority =
          o.balance_priority == Priority::kLinear ? Priority::kAngular : Priority::kLinear;
      break;
    case ViewerAction::kForceUp:
      s->push_force += 10.0;
      return;
    case ViewerAction::kForceDown:
      s->push_force = std::max(0.0, s->push_force - 10.0);
      return;
    case ViewerAction::kDurationUp:
      s->push_duration += 0.05;
      return;
    case ViewerAction::kDurationDown:
      s->push_duration = std::max(0.05, s->push_duration - 0.05);
      return;
    case ViewerAction::kQuit:
      s->quit = true;
      return;
  }
  sim->SetOptions(o);
}

std::string ViewerText(const ViewerSettings& s, const Simulation& sim) {
  const ControlOptions& o = sim.controller().options();
  return fmt::format(
      "{}\n\npush {:.0f} N x {:.2f} s (up/down, pgup/pgdn)\nkeys 1-8: push from 0..315 deg\n"
      "stepping {} (S)  avoidance {} (C)\npriority {} (P)\n{}{}space pause, N step, [ ] speed\n"
      "backspace reset, ctrl+drag: push a body",
      StatusText(sim), s.push_force, s.push_duration, o.stepping ? "on" : "off",
      o.collision_avoidance ? "on" : "off", PriorityName(o.balance_priority),
      s.paused ? "PAUSED\n" : "",
      s.slowdown > 1 ? fmt::format("{:.0f}x slower\n", s.slowdown) : "");
}

namespace {

// The window's input, routed to MuJoCo's camera and perturbation the way
// MuJoCo's own simulate does.
struct Input {
  Renderer* renderer = nullptr;
  Simulation* sim = nullptr;
  ViewerSettings* settings = nullptr;
  bool left = false, right = false, middle = false;
  double x = 0, y = 0;
  double last_click = 0;
};
Input g_input;

void OnKey(GLFWwindow*, int key, int, int act, int) {
  if (act == GLFW_RELEASE) return;
  Apply(KeyCommand(key), g_input.settings, g_input.sim);
}

void OnButton(GLFWwindow* w, int button, int act, int mods) {
  g_input.left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  g_input.right = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  g_input.middle = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
  glfwGetCursorPos(w, &g_input.x, &g_input.y);
  Renderer& r = *g_input.renderer;
  mjvPerturb& pert = r.perturb();
  const mjModel* m = g_input.sim->m();
  mjData* d = g_input.sim->d();
  if (act == GLFW_PRESS && button == GLFW_MOUSE_BUTTON_LEFT) {
    const double now = glfwGetTime();
    if (now - g_input.last_click < 0.3) {  // double click selects a body
      int width, height;
      glfwGetWindowSize(w, &width, &height);
      mjtNum pos[3];
      int geom = -1, flex = -1, skin = -1;
      const int body =
          mjv_select(m, d, &r.option(), static_cast<mjtNum>(width) / height, g_input.x / width,
                     (height - g_input.y) / height, &r.scene(), pos, &geom, &flex, &skin);
      pert.select = body > 0 ? body : 0;
      if (body > 0) {
        mjtNum off[3];
        mju_sub3(off, pos, d->xpos + 3 * body);
        mju_mulMatTVec(pert.localpos, d->xmat + 9 * body, off, 3, 3);
      }
      pert.active = 0;
    }
    g_input.last_click = now;
  }
  pert.active = 0;
  if (act == GLFW_PRESS && (mods & GLFW_MOD_CONTROL) && pert.select > 0) {
    pert.active = button == GLFW_MOUSE_BUTTON_RIGHT ? mjPERT_TRANSLATE : mjPERT_ROTATE;
    mjv_initPerturb(m, d, &r.scene(), &pert);
  }
}

void OnMove(GLFWwindow* w, double x, double y) {
  if (!g_input.left && !g_input.right && !g_input.middle) return;
  const double dx = x - g_input.x, dy = y - g_input.y;
  g_input.x = x;
  g_input.y = y;
  int width, height;
  glfwGetWindowSize(w, &width, &height);
  const bool shift = glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS;
  int action = mjMOUSE_ZOOM;
  if (g_input.right)
    action = shift ? mjMOUSE_MOVE_H : mjMOUSE_MOVE_V;
  else if (g_input.left)
    action = shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V;
  Renderer& r = *g_input.renderer;
  if (r.perturb().active)
    mjv_movePerturb(g_input.sim->m(), g_input.sim->d(), action, dx / height, dy / height,
                    &r.scene(), &r.perturb());
  else
    mjv_moveCamera(g_input.sim->m(), action, dx / height, dy / height, &r.camera());
}

void OnScroll(GLFWwindow*, double, double dy) {
  mjv_moveCamera(g_input.sim->m(), mjMOUSE_ZOOM, 0, -0.05 * dy, &g_input.renderer->camera());
}

}  // namespace

int RunViewer(const Scenario& scenario, int frames) {
  std::string reason;
  bool virtual_screen = false;
  if (!EnsureDisplay(&reason, &virtual_screen)) throw Error("view: " + reason);
  if (virtual_screen)
    fmt::print(stderr,
               "view: no display (DISPLAY is not set): the window opens on a virtual screen that "
               "nobody sees; set DISPLAY to watch, or use mstep render for a video\n");
  Simulation sim(scenario);
  Renderer renderer(sim.m(), 1280, 720, true, "mstep");
  renderer.FrameRobot(sim.robot());
  ViewerSettings settings;
  g_input = Input{&renderer, &sim, &settings};
  GLFWwindow* w = renderer.window();
  glfwSetKeyCallback(w, OnKey);
  glfwSetMouseButtonCallback(w, OnButton);
  glfwSetCursorPosCallback(w, OnMove);
  glfwSetScrollCallback(w, OnScroll);
  sim.SetUserForces([&renderer](const mjModel* m, mjData* d) {
    if (renderer.perturb().active) mjv_applyPerturbForce(m, d, &renderer.perturb());
  });
  using Clock = std::chrono::steady_clock;
  auto last = Clock::now();
  for (int frame = 0; !glfwWindowShouldClose(w) && !settings.quit; ++frame) {
    if (frames > 0 && frame >= frames) break;
    const auto now = Clock::now();
    const double real = std::min(std::chrono::duration<double>(now - last).count(), 0.05);
    last = now;
    if (!settings.paused) {
      const int n = static_cast<int>(std::round(real / settings.slowdown / sim.m()->opt.timestep));
      for (int i = 0; i < std::max(n, 1); ++i) sim.Step();
    } else if (settings.single_step) {
      sim.Step();
      settings.single_step = false;
    }
    renderer.FollowRobot(sim);
    renderer.Draw(sim, ViewerText(settings, sim));
    glfwSwapBuffers(w);
    glfwPollEvents();
  }
  return 0;
}

}  // namespace mstep

// The interactive viewer's logic, apart from the window: what a key does to
// the run (pushes from 8 headings, force and duration, pause, single step,
// slow motion, reset, toggles), so it can be tested without a display.
#pragma once

#include <string>

#include "mstep/simulation.h"

namespace mstep {

enum class ViewerAction {
  kNone,
  kPush,  // with heading_deg
  kTogglePause,
  kSingleStep,
  kSlower,
  kFaster,
  kReset,
  kToggleStepping,
  kToggleAvoidance,
  kTogglePriority,
  kForceUp,
  kForceDown,
  kDurationUp,
  kDurationDown,
  kQuit,
};

struct ViewerCommand {
  ViewerAction action = ViewerAction::kNone;
  double heading_deg = 0.0;
};

struct ViewerSettings {
  double push_force = 100.0;   // N
  double push_duration = 0.3;  // s
  bool paused = false;
  bool single_step = false;  // advance one control tick, then pause
  double slowdown = 1.0;     // 1 real time, 4 four times slower
  bool quit = false;
};

// GLFW key codes to commands: 1-8 push from 0°, 45°, ... 315° (1 forward,
// 3 left); space pause; N single step; [ ] slower/faster; backspace reset;
// S stepping, C collision avoidance, P priority; up/down force ±10 N;
// page up/down duration ±0.05 s; escape quit.
ViewerCommand KeyCommand(int key);

// Carries a command out on the settings and the simulation.
void Apply(const ViewerCommand& c, ViewerSettings* settings, Simulation* sim);

// The viewer's help and settings text.
std::string ViewerText(const ViewerSettings& s, const Simulation& sim);

// Opens the window and runs the scenario live until closed (or for `frames`
// frames if > 0). Returns an exit code.
int RunViewer(const Scenario& scenario, int frames);

}  // namespace mstep

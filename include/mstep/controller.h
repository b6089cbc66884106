// The higher-level controller (the paper's Fig. 3): postural balance until the
// trigger indicator leaves the support polygon, then the reactive stepping
// controller's preparatory, lifting and landing phases (Sec. III), then a new
// decision. The phase is the only state; one function owns every transition.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "mstep/balance.h"
#include "mstep/config.h"
#include "mstep/momentum_controller.h"
#include "mstep/robot.h"
#include "mstep/stepping_geometry.h"

namespace mstep {

enum class Phase { kBalance, kPreparatory, kLifting, kLanding, kCount };
const char* PhaseName(Phase p);

// The events the transition function decides on, computed each tick.
struct PhaseSignals {
  bool stepping_enabled = true;
  bool trigger_outside = false;  // trigger indicator outside the support polygon
  bool settled = true;           // settle_time passed since the last touchdown
  bool lift_outside = false;     // lift indicator outside the scaled polygon
  bool near_target = false;  // swing foot within landing_distance of s_proj (or lifted long enough)
  bool touchdown = false;    // swing foot touched the ground after lifting off
  bool recovered = false;    // back inside: preparatory phase abandoned
};

// The one transition function of the phase machine.
Phase NextPhase(Phase current, const PhaseSignals& signals);

// Runtime switches (scenario options, viewer toggles).
struct ControlOptions {
  bool stepping = true;
  bool collision_avoidance = true;
  Priority balance_priority = Priority::kLinear;
};

// A step the robot took.
struct StepRecord {
  Side foot = Side::kRight;
  double lift_time = 0.0;
  double land_time = -1.0;  // < 0 while in the air
  Eigen::Vector2d lift_pos = Eigen::Vector2d::Zero();
  Eigen::Vector2d land_pos = Eigen::Vector2d::Zero();
  // Each foot's CoP (left, right) the controller planned at the instant of
  // lift, foot frame, about the sole centre (m).
  std::array<Eigen::Vector2d, 2> lift_cop{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  // The same as the simulation measured it (the contacts of the step before
  // the lift), and whether the foot touched the ground then; filled by
  // Simulation.
  std::array<Eigen::Vector2d, 2> lift_cop_measured{Eigen::Vector2d::Zero(),
                                                   Eigen::Vector2d::Zero()};
  std::array<bool, 2> lift_contact{false, false};
  double length = 0.0;     // horizontal distance the foot travelled (m)
  bool crossover = false;  // it landed across the support foot (as decided at touchdown)
};

// What a tick decided, for logs and drawing.
struct ControllerTelemetry {
  Phase phase = Phase::kBalance;
  Side swing = Side::kRight;
  // The desired CoPs of eq. 9-10 with the trigger's, the lift's (the paper's
  // p_l) and the target's gains; the paper's s_des is p_target's, and with
  // target_indicator: capture_point p_target is the capture point.
  Eigen::Vector2d p_trigger = Eigen::Vector2d::Zero();
  Eigen::Vector2d p_lift = Eigen::Vector2d::Zero();
  Eigen::Vector2d p_target = Eigen::Vector2d::Zero();
  // The step's target: the paper's s'_des (Sec. III-D, after collision
  // avoidance); s_des_raw is s_des before avoidance, after the reach bound,
  // the stance width and the crossover rules.
  Eigen::Vector2d s_des = Eigen::Vector2d::Zero();
  Eigen::Vector2d s_des_raw = Eigen::Vector2d::Zero();
  Eigen::Vector3d s_proj = Eigen::Vector3d::Zero();
  Eigen::Vector3d r_Gd = Eigen::Vector3d::Zero();
  SupportPolygon polygon;
  bool has_step_target = false;   // s_des and s_proj hold values
  bool avoidance_active = false;  // s_des moved out of the triangle
  bool detour_active = false;     // the swing foot is steered around the support foot
  bool crossover = false;         // the step lands across the support foot (its own swing gains)
};

class Controller {
 public:
  // `config` is what runs: the robot's own gains (RobotModel::
  // controller_overrides) already applied, as Simulation does. Its times,
  // rates and stiffnesses are scaled to the robot's (ScaleTimes) here.
  Controller(const RobotModel& robot, const ControllerConfig& config,
             const ControlOptions& options);

  // One control tick: reads d and state, writes the motor commands.
  void Tick(const mjData* d, const RobotState& state, double* ctrl);

  void set_options(const ControlOptions& o) { options_ = o; }
  const ControlOptions& options() const { return options_; }
  const ControllerTelemetry& telemetry() const { return telemetry_; }
  const MomentumInputs& inputs() const { return inputs_; }
  const MomentumOutputs& outputs() const { return outputs_; }
  const std::vector<StepRecord>& steps() const { return steps_; }
  int solver_failures() const { return solver_failures_; }
  Phase phase() const { return phase_; }
  const ControllerConfig& config() const { return config_; }

 private:
  void StepTarget(const RobotState& s);
  void SteppingInputs(const RobotState& s);
  void EnterPhase(Phase next, const RobotState& s);
  void PlaceLooseFoot(const RobotState& s);
  // Which foot, if one, is off the ground and stays off: clearly lifted for
  // loose_foot_time, and not the foot of a step that has just landed (it may
  // bounce). -1: neither.
  int LiftedFoot(const RobotState& s) const;
  // A timed swing's time left to its planned touchdown (step_time before the lift).
  double TimeToTouchdown(const RobotState& s) const;
  void SetSwingGains(bool crossover, MomentumInputs* in) const;

  const RobotModel& robot_;
  ControllerConfig config_;
  ControlOptions options_;
  MomentumController momentum_;
  StepLengths lengths_;  // the stepping gains' lengths for this robot (m)
  MomentumInputs inputs_;
  MomentumOutputs outputs_;
  ControllerTelemetry telemetry_;
  double gravity_ = 9.81;

  // The stepping state: the phase, its swing foot and when things happened.
  Phase phase_ = Phase::kBalance;
  double phase_start_ = 0.0;
  Side swing_ = Side::kRight;
  bool swing_lifted_ = false;
  double clear_since_ = -1.0;  // the swing sole at lift_clearance since (-1: not yet)
  bool crossover_ = false;  // the swing foot lands across the support foot
  double last_touchdown_ = -1e9;
  std::array<double, 2> lifted_since_{-1.0, -1.0};  // each foot off the ground since (-1: down)
  std::vector<StepRecord> steps_;
  int solver_failures_ = 0;
};

}  // namespace mstep

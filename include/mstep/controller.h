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

namespace mstep {

enum class Phase { kBalance, kPreparatory, kLifting, kLanding, kCount };
const char* PhaseName(Phase p);

// The events the transition function decides on, computed each tick.
struct PhaseSignals {
  bool stepping_enabled = true;
  bool trigger_outside = false;  // trigger indicator outside the support polygon
  bool settled = true;           // settle_time passed since the last touchdown
  bool lift_outside = false;     // lift indicator outside the scaled polygon
  bool swing_unloaded = true;    // the swing foot carries (almost) no load
  bool near_target = false;  // swing foot within landing_distance of s_proj (or lifted long enough)
  bool touchdown = false;    // swing foot touched the ground after lifting off
  bool recovered = false;    // back inside: preparatory phase abandoned
};

// Which foot swings toward `target` (the target indicator, at the
// preparatory phase's start): the farther one (Sec. III-B), or with
// side_step, for a target beside the stance beyond a foot, that foot (a side
// step) -- unless it was `last_swing` (the step just taken), when the other
// follows it.
Side ChooseSwingFoot(const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                     const Eigen::Vector2d& target, bool side_step,
                     const Side* last_swing = nullptr);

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
  Eigen::Vector2d p_trigger = Eigen::Vector2d::Zero();  // desired CoPs, eq. 9-10
  Eigen::Vector2d p_lift = Eigen::Vector2d::Zero();
  Eigen::Vector2d p_target = Eigen::Vector2d::Zero();
  Eigen::Vector2d s_des = Eigen::Vector2d::Zero();      // after avoidance
  Eigen::Vector2d s_des_raw = Eigen::Vector2d::Zero();  // before avoidance
  Eigen::Vector3d s_proj = Eigen::Vector3d::Zero();
  Eigen::Vector3d r_Gd = Eigen::Vector3d::Zero();
  SupportPolygon polygon;
  bool has_step_target = false;   // s_des and s_proj hold values
  bool avoidance_active = false;  // s_des moved out of the triangle
  bool detour_active = false;     // the swing foot is steered around the support foot
  bool crossover = false;         // the step lands across the support foot (its own swing gains)
};

// Collision avoidance (Sec. III-D): moves s_des out of the isosceles
// triangle with base 2 L_0 at the support foot's centre, height L_d along the
// line from the swing foot's ground point through it. Returns true if moved.
bool AvoidFootCollision(const Eigen::Vector2d& swing, const Eigen::Vector2d& support, double l0,
                        double ld, Eigen::Vector2d* s_des);

// The swing foot's path around the support foot (extends Sec. III-D): the
// swing sole's centre keeps out of a box about the support sole's centre,
// aligned with its heading, of half extents `half_size` (the sole's length
// and width plus a clearance: inside it the two soles would overlap). If the
// straight line from the swing foot to its target crosses the box, `via` is
// set to the corner of the box on the shortest way round (or, if the corner
// is nearer than `lookahead`, to the point `lookahead` from the swing foot on
// the line through it, when that line stays clear of the box), and true
// returned.
bool DetourAroundSupport(const Eigen::Vector2d& swing, const Eigen::Vector2d& target,
                         const Eigen::Vector2d& support, const Eigen::Vector2d& support_forward,
                         const Eigen::Vector2d& half_size, double lookahead, Eigen::Vector2d* via);

// Where the swing sole's centre keeps out of, about the support sole's centre
// and along its heading, both soles heading the same way (extends Sec.
// III-D). Behind and beside the support foot: where the soles would overlap.
// In front: where the swing sole would hit the support shank, for in front of
// the shank it passes over the support toes, its sole `height` above the
// support sole's (the ankle's height). Each edge is `clearance` further out.
struct KeepOut {
  double back = 0.0, front = 0.0;  // along the support foot's x (m; back < 0 < front)
  double half_width = 0.0;         // to either side (m)
  double height = 0.0;             // above the support sole, passing over it (m)
};
KeepOut SupportKeepOut(const FootModel& support, const FootModel& swing, double clearance);

// Whether a swing sole centred at `swing` is clear of the support sole (the
// two would not overlap, both heading along `support_forward`). If not,
// `spot` is where it is clear: straight out across the support sole's nearer
// edge, `clearance` beyond; if so, `spot` is `swing`.
bool ClearOfSupportSole(const Eigen::Vector2d& swing, const Eigen::Vector2d& support,
                        const Eigen::Vector2d& support_forward, const FootModel& support_foot,
                        const FootModel& swing_foot, double clearance, Eigen::Vector2d* spot);

// s_proj (Fig. 6): the point at distance L from the CoM toward s_des.
Eigen::Vector3d ProjectStepTarget(const Eigen::Vector3d& com, const Eigen::Vector3d& s_des,
                                  double L);

class Controller {
 public:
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
  void SetSwingGains(bool crossover, MomentumInputs* in) const;

  const RobotModel& robot_;
  ControllerConfig config_;
  ControlOptions options_;
  MomentumController momentum_;
  MomentumInputs inputs_;
  MomentumOutputs outputs_;
  ControllerTelemetry telemetry_;
  double gravity_ = 9.81;

  // The stepping state: the phase, its swing foot and when things happened.
  Phase phase_ = Phase::kBalance;
  double phase_start_ = 0.0;
  Side swing_ = Side::kRight;
  bool swing_lifted_ = false;
  bool crossover_ = false;  // the swing foot lands across the support foot
  double last_touchdown_ = -1e9;
  std::vector<StepRecord> steps_;
  int solver_failures_ = 0;
};

}  // namespace mstep

// The simulation harness: the robot in MuJoCo with the controller every step,
// pushes and thrown boxes, fall detection, and the run's log and summary.
#pragma once

#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mstep/config.h"
#include "mstep/controller.h"
#include "mstep/robot.h"

namespace mstep {

// Measured contact of one foot with the ground (from MuJoCo's solver).
struct MeasuredFoot {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();
  bool contact = false;
};

struct RunSummary {
  bool fell = false;
  double fall_time = -1.0;  // < 0: did not fall
  std::string fall_reason;
  // At the end: on both feet, at rest and upright (trunk within 0.1 rad of
  // its lean in the standing pose, CoM above 90 % of its standing height).
  bool recovered = false;
  bool upright = false;  // the trunk and the CoM as above, at the end
  std::vector<StepRecord> steps;
  int foot_collisions = 0;  // swing-foot contacts with the other leg
  double max_com_speed = 0.0;
  Eigen::Vector3d initial_com = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector2d, 2> initial_feet{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  Eigen::Vector3d final_com = Eigen::Vector3d::Zero();
  int solver_failures = 0;
  double sim_time = 0.0;
  double wall_time = 0.0;
  double max_root_residual = 0.0;
  // MuJoCo's warnings during the run (each counted once per step it is
  // raised); an unstable simulation (a bad qpos, qvel, qacc or ctrl) ends the
  // run as fallen with fall_reason "simulation unstable".
  int mujoco_warnings = 0;
  // How far the trunk leant from upright (rad, either way) and how low the
  // CoM went (m) over the run.
  double max_trunk_pitch = 0.0;
  double max_trunk_roll = 0.0;
  double max_trunk_tilt = 0.0;  // the trunk's axis from vertical (rad), whichever way
  double min_com_height = 0.0;
  bool timed_out = false;  // stopped at the scenario's max_wall_time
  // MuJoCo found a bad number (qpos, qvel, qacc or ctrl) and reset the data:
  // the run ends there, fallen, and nothing of its end state is upright.
  bool unstable = false;
};

// MJCF bodies for the scenario's boxes, to compose into the robot's model.
std::string BoxesMjcf(const std::vector<Box>& boxes);
// The body of the scenario's box i in the composed model.
std::string BoxBodyName(std::size_t i);

// The names of log.csv's columns, in order; also the columns of a recorded log.
std::vector<std::string> LogColumnNames();

// A run: the robot and the controller, the scenario's pushes and boxes, fall
// detection, the log and the summary. Controllers hold references into it, so
// it is neither copied nor moved.
class Simulation {
 public:
  // Loads the robot (with the scenario's boxes) and the controller config.
  explicit Simulation(const Scenario& scenario);
  // An already-loaded controller config.
  Simulation(const Scenario& scenario, const ControllerConfig& config);
  // A caller's own model and data (the robot's MJCF, loaded by the caller),
  // which it keeps owning and stepping: see Control(). The data's state is
  // the caller's; Reset() puts it in the standing pose. No boxes.
  Simulation(const Scenario& scenario, const ControllerConfig& config, mjModel* m, mjData* d);
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // One control tick and one physics step: BeginStep(), mj_step2, EndStep().
  void Step();
  // The control half of a step: mj_step1, the controller's tick (writes
  // d->ctrl) and the pushes (d->xfrc_applied). The caller then steps the
  // physics (mj_step2, or a whole mj_step, which gives the same result).
  void BeginStep();
  // After the physics step: measured contacts, fall detection, the log row.
  void EndStep();
  // For a caller's loop that calls mj_step itself: EndStep() for the last
  // physics step if there was one, then BeginStep().
  void Control();
  // EndStep() for the last physics step of Control()'s loop, if pending.
  void FinishControl();
  // Keeps each log row in memory from now on (see LogRows()), with room made
  // for reserve_rows; with max_rows > 0 only the last max_rows (a loop that
  // runs for hours would otherwise hold every tick), room made for them all.
  void RecordLog(std::size_t reserve_rows, std::size_t max_rows = 0);
  // The recorded rows in time order, LogColumnNames().size() values a row
  // (NaN: no value).
  std::vector<double> LogRows() const;
  bool external() const { return external_; }
  // Runs to sim_time (or shortly after a fall), logging if a log is open.
  RunSummary Run();
  // Writes log.csv rows each step from now on.
  void OpenLog(const std::string& path);
  void CloseLog();

  // The state the run ends with, filled as it goes.
  RunSummary Summary() const;
  // Back to the standing pose at time 0, with a new controller.
  void Reset();

  const RobotModel& robot() const { return robot_; }
  const mjModel* m() const { return robot_.m(); }
  mjData* d() { return data_.get(); }
  const mjData* d() const { return data_.get(); }
  Controller& controller() { return *controller_; }
  const Controller& controller() const { return *controller_; }
  // Measured CoP of all ground contacts of the feet, last step.
  const Eigen::Vector2d& cop() const { return cop_; }
  const RobotState& state() const { return state_; }
  const Scenario& scenario() const { return scenario_; }
  // The controller config that runs (the scenario's priority applied).
  const ControllerConfig& config() const { return config_; }
  const MeasuredFoot& measured(Side s) const { return measured_[Index(s)]; }
  const Eigen::Vector3d& push_force() const { return push_force_; }
  bool fallen() const { return summary_.fell; }
  // Nothing more to judge: the simulation went unstable, or the robot fell
  // a while ago (Run() stops here).
  bool RunOver() const;
  // The run cannot go on: fallen, or the simulation went unstable.
  bool unstable() const { return unstable_; }
  Eigen::Matrix3d TrunkFrame() const;  // world from the trunk's axes (forward, left, up)
  // Trunk pitch (forward +) from the vertical, and roll (leftward +) out of
  // the sagittal plane (rad).
  Eigen::Vector2d TrunkTilt() const;

  // An extra push (viewer, tools) from now on.
  void AddPush(const Push& push);
  // Called each step after the scenario's forces are set, to add others to
  // d->xfrc_applied (the viewer's mouse perturbation).
  void SetUserForces(std::function<void(const mjModel*, mjData*)> f) {
    user_forces_ = std::move(f);
  }
  // Runtime switches (viewer toggles).
  void SetOptions(const ControlOptions& o) { controller_->set_options(o); }
  // Off: mstep's controller does not run and d->ctrl is the caller's (a
  // controller of their own, judged as mstep's is: the same pushes, fall
  // detection and summary; the log's controller columns are empty).
  void SetDrive(bool on) { drive_ = on; }
  bool drive() const { return drive_; }

 private:
  void Init();
  void CheckScenario();
  void ResetRun();
  void RecordStart();
  void FillLogRow(double* row) const;
  void ApplyPerturbations();
  void MeasureContacts();
  void DetectFall();
  void ReadWarnings();
  void WriteLogRow();

  Scenario scenario_;
  ControllerConfig config_;
  RobotModel robot_;
  MjDataPtr data_;
  std::unique_ptr<RobotStateWorkspace> workspace_;
  RobotState state_;
  std::unique_ptr<Controller> controller_;
  std::vector<int> box_bodies_;
  std::vector<bool> box_released_;
  std::array<MeasuredFoot, 2> measured_;
  // Measured CoPs at each lift, in step order (see StepRecord).
  std::vector<std::pair<std::array<Eigen::Vector2d, 2>, std::array<bool, 2>>> lift_measured_;
  Eigen::Vector2d cop_ = Eigen::Vector2d::Zero();
  Eigen::Vector3d push_force_ = Eigen::Vector3d::Zero();
  std::vector<std::array<bool, 2>> leg_of_body_;  // body -> {left leg, right leg}
  std::vector<int> foot_of_body_;  // per body: the foot (side) it belongs to, -1 if none
  bool in_collision_ = false;
  int fall_body_ = -1;
  RunSummary summary_;
  std::FILE* log_ = nullptr;
  std::function<void(const mjModel*, mjData*)> user_forces_;
  std::vector<double> applied_;  // what ApplyPerturbations added to xfrc_applied
  bool external_ = false;        // the caller owns and steps the model and data
  bool pending_ = false;         // Control(): a physics step to end
  bool started_ = false;         // the run's start recorded
  bool drive_ = true;            // mstep's controller writes d->ctrl
  bool record_log_ = false;
  bool unstable_ = false;
  // The trunk's pitch and roll in the standing pose (a robot may stand with
  // its torso leant): upright is within kUprightTilt of them.
  Eigen::Vector2d standing_tilt_ = Eigen::Vector2d::Zero();
  std::array<int, mjNWARNING> warnings_seen_{};
  double last_time_ = 0.0;
  std::vector<Push> scenario_pushes_;  // the scenario's own, without AddPush's
  std::vector<double> log_rows_;
  std::size_t log_max_rows_ = 0;  // 0: every row
  std::size_t log_oldest_ = 0;    // with log_max_rows_ rows held, the oldest's index
};

// Writes summary.json.
void WriteSummaryJson(const RunSummary& s, const std::string& path);

// Writes steps.csv: one row a step, plus the feet where they stood at the start
// (rows with step 0), for plotting footprints.
void WriteStepsCsv(const RunSummary& s, const RobotModel& robot, const std::string& path);

// Writes a run's outputs into dir: summary.json and steps.csv.
void WriteRunOutputs(const RunSummary& s, const RobotModel& robot, const std::string& dir);

}  // namespace mstep

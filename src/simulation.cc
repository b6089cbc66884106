#include "mstep/simulation.h"

#include <fmt/format.h>
#include <fmt/os.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <string_view>

namespace mstep {

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kBoxLaunchDistance = 1.0;  // m from the trunk at release
constexpr double kRestSpeed = 0.1;          // CoM speed counted as at rest (m/s)
// Upright: the trunk within this of its standing pose's lean (vertical, for
// most robots), in pitch and in roll (rad), and
// the CoM above this fraction of its standing height (a split stance lowers
// it a little, a crouch or a fold more).
constexpr double kUprightTilt = 0.1;
constexpr double kUprightHeight = 0.9;
constexpr double kAfterFall = 0.5;          // simulated after a fall (s)

Eigen::Vector3d Heading(double deg) { return {std::cos(deg * kDeg), std::sin(deg * kDeg), 0.0}; }

// Pitch and roll of a trunk frame R (world from forward, left, up). Roll is
// the lean out of the sagittal plane, so a trunk pitched past the horizontal
// (folded forward) reads its small roll, not one near π.
Eigen::Vector2d Tilt(const Eigen::Matrix3d& R) {
  return {std::atan2(R(0, 2), R(2, 2)), std::atan2(-R(1, 2), std::hypot(R(0, 2), R(2, 2)))};
}
}  // namespace

std::string BoxBodyName(std::size_t i) { return kExtraPrefix + std::string("box") + std::to_string(i); }

std::string BoxesMjcf(const std::vector<Box>& boxes) {
  std::string xml;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Box& b = boxes[i];
    // Parked far away until released.
    xml += fmt::format(
        "<body name=\"box{0}\" pos=\"{1} 0 {2}\"><freejoint name=\"box{0}\"/>"
        "<geom type=\"box\" size=\"{3} {4} {5}\" mass=\"{6}\" contype=\"1\" "
        "conaffinity=\"7\" rgba=\"0.85 0.55 0.2 1\"/></body>\n",
        i, 50.0 + 5.0 * i, b.size.z() / 2, b.size.x() / 2, b.size.y() / 2, b.size.z() / 2, b.mass);
  }
  return xml;
}

Simulation::Simulation(const Scenario& scenario)
    : Simulation(scenario, LoadControllerConfig(scenario.controller)) {}

Simulation::Simulation(const Scenario& scenario, const ControllerConfig& config)
    : scenario_(scenario),
      config_(config),
      robot_(LoadRobot(scenario.robot, BoxesMjcf(scenario.boxes))) {
  CheckScenario();
  data_.reset(mj_makeData(robot_.m()));
  Init();
  Reset();
}

Simulation::Simulation(const Scenario& scenario, const ControllerConfig& config, mjModel* m,
                       mjData* d)
    : scenario_(scenario), config_(config), robot_(DescribeRobot(scenario.robot, m)) {
  if (!scenario_.boxes.empty())
    throw Error("boxes: thrown boxes need the model mstep composes; run the scenario instead");
  CheckScenario();
  data_ = MjDataPtr(d, MjDataDeleter{false});
  external_ = true;
  Init();
  ResetRun();
}

void Simulation::CheckScenario() {
  // The robot's own gains, so that config() is what runs.
  config_ =
      WithOverrides(config_, robot_.controller_overrides, robot_.description_path + ": controller");
  config_ = WithOverrides(config_, scenario_.gains, "gains");  // the run's own, last
  scenario_pushes_ = scenario_.pushes;
  if (!scenario_.options.priority.empty())
    config_.balance_priority = config_.balance_priority_stepping =
        ParsePriority(scenario_.options.priority, "options.priority");
  for (std::size_t i = 0; i < scenario_.pushes.size(); ++i) {
    const std::string& body = scenario_.pushes[i].body;
    if (body.empty() || mj_name2id(robot_.m(), mjOBJ_BODY, body.c_str()) >= 0) continue;
    std::vector<std::string> bodies;
    for (int b = 1; b < robot_.m()->nbody; ++b)
      if (const char* name = mj_id2name(robot_.m(), mjOBJ_BODY, b)) bodies.emplace_back(name);
    const std::string nearest = NearestWord(body, bodies);
    throw Error(fmt::format("{}: pushes[{}].body: no body named '{}' in the robot ({}){}",
                            scenario_.source, i, body, scenario_.robot,
                            nearest.empty() ? "" : "; did you mean '" + nearest + "'?"));
  }
}

void Simulation::Init() {
  const mjModel* m = robot_.m();
  workspace_ = std::make_unique<RobotStateWorkspace>(robot_);
  state_ = RobotState(robot_.nv());
  ControlOptions options;
  options.stepping = scenario_.options.stepping;
  options.collision_avoidance = scenario_.options.collision_avoidance;
  options.balance_priority =
      options.stepping ? config_.balance_priority_stepping : config_.balance_priority;
  controller_ = std::make_unique<Controller>(robot_, config_, options);

  box_bodies_.clear();
  for (std::size_t i = 0; i < scenario_.boxes.size(); ++i)
    box_bodies_.push_back(mj_name2id(m, mjOBJ_BODY, BoxBodyName(i).c_str()));
  box_released_.assign(scenario_.boxes.size(), false);

  leg_of_body_.assign(m->nbody, {false, false});
  foot_of_body_.assign(m->nbody, -1);
  for (int side = 0; side < 2; ++side) {
    for (int b = robot_.feet[side].body; b > 0 && b != robot_.pelvis; b = m->body_parentid[b])
      leg_of_body_[b][side] = true;
    for (int b : robot_.feet[side].bodies) {
      leg_of_body_[b][side] = true;
      foot_of_body_[b] = side;
    }
  }
  applied_.assign(6 * m->nbody, 0.0);

  MjDataPtr standing(mj_makeData(m));
  for (int i = 0; i < m->nq; ++i) standing->qpos[i] = robot_.default_qpos[i];
  mj_kinematics(m, standing.get());
  standing_tilt_ =
      Tilt(robot_.TrunkFrame(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
          standing->xmat + 9 * robot_.trunk)));
}

void Simulation::Reset() {
  const mjModel* m = robot_.m();
  scenario_.pushes = scenario_pushes_;  // pushes added since were for the run before
  mj_resetData(m, data_.get());
  for (int i = 0; i < m->nq; ++i) data_->qpos[i] = robot_.default_qpos[i];
  mj_forward(m, data_.get());
  // state() is read before the first step (a run's start): make it the start's.
  ComputeRobotState(robot_, data_.get(), workspace_.get(), &state_);
  std::fill(applied_.begin(), applied_.end(), 0.0);
  ResetRun();
  RecordStart();
}

void Simulation::ResetRun() {
  ControlOptions options;
  if (controller_) {
    options = controller_->options();
  } else {
    options.stepping = scenario_.options.stepping;
    options.collision_avoidance = scenario_.options.collision_avoidance;
    options.balance_priority =
        options.stepping ? config_.balance_priority_stepping : config_.balance_priority;
  }
  controller_ = std::make_unique<Controller>(robot_, config_, options);
  box_released_.assign(scenario_.boxes.size(), false);
  summary_ = RunSummary{};
  lift_measured_.clear();
  lift_measured_.reserve(4096);  // as the controller's steps
  for (auto& f : measured_) f = MeasuredFoot{};
  cop_.setZero();
  in_collision_ = false;
  fall_body_ = -1;
  push_force_.setZero();
  pending_ = false;
  started_ = false;
  unstable_ = false;
  for (int w = 0; w < mjNWARNING; ++w) warnings_seen_[w] = data_->warning[w].number;
  last_time_ = data_->time;
  log_rows_.clear();
  log_oldest_ = 0;
}

void Simulation::RecordStart() {
  started_ = true;
  summary_.min_com_height = data_->subtree_com[3 * robot_.pelvis + 2];
  summary_.initial_com = Eigen::Map<const Eigen::Vector3d>(data_->subtree_com + 3 * robot_.pelvis);
  for (int side = 0; side < 2; ++side) {
    const FootModel& f = robot_.feet[side];
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(data_->xmat +
                                                                           9 * f.body);
    summary_.initial_feet[side] =
        (Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * f.body) + R * f.sole_center).head<2>();
  }
}

void Simulation::AddPush(const Push& push) { scenario_.pushes.push_back(push); }

void Simulation::ApplyPerturbations() {
  const mjModel* m = robot_.m();
  mjData* d = data_.get();
  const double t = d->time;
  // Our own loop owns xfrc_applied; in a caller's loop, only what was added
  // here last step is taken back, so the caller's own forces stay.
  if (external_) {
    for (int i = 0; i < 6 * m->nbody; ++i) d->xfrc_applied[i] -= applied_[i];
  } else {
    for (int i = 0; i < 6 * m->nbody; ++i) d->xfrc_applied[i] = 0;
  }
  std::fill(applied_.begin(), applied_.end(), 0.0);
  push_force_.setZero();
  for (const Push& p : scenario_.pushes) {
    if (t < p.time || t >= p.time + p.duration) continue;
    const int body = p.body.empty() ? robot_.trunk : mj_name2id(m, mjOBJ_BODY, p.body.c_str());
    const Eigen::Vector3d f = p.force * Heading(p.heading_deg);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * body);
    const Eigen::Vector3d at = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * body) + R * p.point;
    const Eigen::Vector3d arm = at - Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * body);
    Eigen::Map<Eigen::Vector3d>(applied_.data() + 6 * body) += f;
    Eigen::Map<Eigen::Vector3d>(applied_.data() + 6 * body + 3) += arm.cross(f);
    push_force_ += f;
  }
  for (int i = 0; i < 6 * m->nbody; ++i) d->xfrc_applied[i] += applied_[i];
  // Release boxes: 1 m before the trunk, aimed to hit it at their height.
  for (std::size_t i = 0; i < scenario_.boxes.size(); ++i) {
    const Box& b = scenario_.boxes[i];
    if (box_released_[i] || t < b.time) continue;
    box_released_[i] = true;
    const Eigen::Vector3d dir = Heading(b.heading_deg);
    Eigen::Vector3d target = Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * robot_.trunk);
    target.z() = b.height;
    const Eigen::Vector3d start = target - kBoxLaunchDistance * dir;
    const double flight = kBoxLaunchDistance / std::max(b.speed, 1e-3);
    const int q = m->jnt_qposadr[m->body_jntadr[box_bodies_[i]]];
    const int v = m->jnt_dofadr[m->body_jntadr[box_bodies_[i]]];
    for (int k = 0; k < 3; ++k) d->qpos[q + k] = start[k];
    d->qpos[q + 3] = 1;
    d->qpos[q + 4] = d->qpos[q + 5] = d->qpos[q + 6] = 0;
    for (int k = 0; k < 3; ++k) d->qvel[v + k] = b.speed * dir[k];
    d->qvel[v + 2] += 0.5 * -m->opt.gravity[2] * flight;  // drop compensation
    for (int k = 3; k < 6; ++k) d->qvel[v + k] = 0;
  }
  if (user_forces_) user_forces_(m, d);
}

void Simulation::MeasureContacts() {
  const mjModel* m = robot_.m();
  const mjData* d = data_.get();
  std::array<double, 2> fz{0, 0};
  std::array<Eigen::Vector2d, 2> moment{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  for (auto& f : measured_) f = MeasuredFoot{};
  bool legs_touch = false;
  const Side swing = controller_->telemetry().swing;
  const Phase phase = controller_->phase();
  const bool swinging = phase == Phase::kLifting || phase == Phase::kLanding;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const int b1 = m->geom_bodyid[con.geom1], b2 = m->geom_bodyid[con.geom2];
    if (swinging) {
      const int sw = Index(swing), st = 1 - sw;
      if ((leg_of_body_[b1][sw] && leg_of_body_[b2][st]) ||
          (leg_of_body_[b2][sw] && leg_of_body_[b1][st]))
        legs_touch = true;
    }
    // A contact of the ground with any body of a foot is the foot's.
    const int other = b1 == 0 ? b2 : b2 == 0 ? b1 : 0;
    for (int side = 0; side < 2; ++side) {
      if (other <= 0 || foot_of_body_[other] != side) continue;
      double f6[6];
      mj_contactForce(m, d, c, f6);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(con.frame);
      Eigen::Vector3d f = frame.transpose() * Eigen::Vector3d(f6[0], f6[1], f6[2]);
      if (b1 == other) f = -f;  // the force on the foot
      measured_[side].force += f;
      fz[side] += f.z();
      moment[side] += f.z() * Eigen::Vector2d(con.pos[0], con.pos[1]);
    }
  }
  double total = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int side = 0; side < 2; ++side) {
    // In contact: touching the floor and pressing on it (a touching contact
    // can carry no force, and then has no CoP).
    measured_[side].contact = fz[side] > 1e-6;
    if (measured_[side].contact) measured_[side].cop = moment[side] / fz[side];
    total += fz[side];
    sum += moment[side];
  }
  if (total > 1e-6) cop_ = sum / total;
  if (legs_touch && !in_collision_) ++summary_.foot_collisions;
  in_collision_ = legs_touch;
}

void Simulation::DetectFall() {
  if (summary_.fell) return;
  const mjModel* m = robot_.m();
  const mjData* d = data_.get();
  int body = -1;
  for (int c = 0; c < d->ncon && body < 0; ++c) {
    const int b1 = m->geom_bodyid[d->contact[c].geom1];
    const int b2 = m->geom_bodyid[d->contact[c].geom2];
    const int other = b1 == 0 ? b2 : b2 == 0 ? b1 : -1;
    if (other <= 0 || m->body_rootid[other] != robot_.pelvis) continue;
    if (foot_of_body_[other] < 0) body = other;
  }
  const bool low = d->xpos[3 * robot_.pelvis + 2] < 0.6 * robot_.standing_pelvis_height;
  if (body >= 0 || low) {
    summary_.fell = true;
    summary_.fall_time = d->time;
    fall_body_ = body;  // the reason is spelled out in Summary(), off the loop
  }
}

void Simulation::BeginStep() {
  const mjModel* m = robot_.m();
  mjData* d = data_.get();
  mj_step1(m, d);
  ComputeRobotState(robot_, d, workspace_.get(), &state_);
  if (!started_) RecordStart();
  const std::size_t steps_before = controller_->steps().size();
  if (drive_) controller_->Tick(d, state_, d->ctrl);
  if (controller_->steps().size() > steps_before) {
    // A lift this tick: the CoPs the contacts of the last step measured, in
    // each foot's frame about its sole centre.
    std::array<Eigen::Vector2d, 2> cop{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
    std::array<bool, 2> contact{false, false};
    for (int side = 0; side < 2; ++side) {
      const FootState& f = state_.feet[side];
      contact[side] = measured_[side].contact;
      if (!contact[side]) continue;
      const Eigen::Vector3d p(measured_[side].cop.x(), measured_[side].cop.y(), f.position.z());
      cop[side] = (f.rotation.transpose() * (p - f.position)).head<2>();
    }
    lift_measured_.emplace_back(cop, contact);
  }
  ApplyPerturbations();
}

void Simulation::ReadWarnings() {
  const mjData* d = data_.get();
  bool bad = d->time < last_time_;  // MuJoCo reset the data after a bad number
  for (int w = 0; w < mjNWARNING; ++w) {
    const int n = d->warning[w].number;
    if (n == warnings_seen_[w]) continue;
    summary_.mujoco_warnings += 1;
    if (w == mjWARN_BADQPOS || w == mjWARN_BADQVEL || w == mjWARN_BADQACC || w == mjWARN_BADCTRL)
      bad = true;
    warnings_seen_[w] = n;
  }
  if (!bad) last_time_ = d->time;
  if (bad && !unstable_) {
    unstable_ = true;
    if (!summary_.fell) {
      summary_.fell = true;
      summary_.fall_time = last_time_;  // the time MuJoCo found the bad number at
      fall_body_ = -2;
    }
  }
}

void Simulation::EndStep() {
  ReadWarnings();
  MeasureContacts();
  DetectFall();
  summary_.max_com_speed = std::max(summary_.max_com_speed, state_.com_vel.norm());
  const Eigen::Vector2d tilt = TrunkTilt();
  summary_.max_trunk_pitch = std::max(summary_.max_trunk_pitch, std::abs(tilt.x()));
  summary_.max_trunk_roll = std::max(summary_.max_trunk_roll, std::abs(tilt.y()));
  summary_.max_trunk_tilt =
      std::max(summary_.max_trunk_tilt, std::acos(std::clamp(TrunkFrame()(2, 2), -1.0, 1.0)));
  summary_.min_com_height = std::min(summary_.min_com_height, state_.com.z());
  summary_.max_root_residual =
      std::max(summary_.max_root_residual, controller_->outputs().root_residual);
  if (log_ || record_log_) WriteLogRow();
}

void Simulation::Step() {
  BeginStep();
  mj_step2(robot_.m(), data_.get());
  EndStep();
}

void Simulation::Control() {
  if (pending_) EndStep();
  BeginStep();
  pending_ = true;
}

void Simulation::FinishControl() {
  if (pending_) EndStep();
  pending_ = false;
}

RunSummary Simulation::Run() {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  for (long tick = 0; data_->time < scenario_.sim_time - 1e-9; ++tick) {
    Step();
    if (RunOver()) break;
    if (tick % 256 == 0 && elapsed() > scenario_.options.max_wall_time) {
      summary_.timed_out = true;
      break;
    }
  }
  RunSummary s = Summary();
  s.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

bool Simulation::RunOver() const {
  return unstable_ || (summary_.fell && data_->time > summary_.fall_time + kAfterFall);
}

RunSummary Simulation::Summary() const {
  RunSummary s = summary_;
  if (s.fell)
    s.fall_reason = fall_body_ >= 0 ? std::string(mj_id2name(robot_.m(), mjOBJ_BODY, fall_body_)) +
                                          " touched the ground"
                    : fall_body_ == -2 ? "simulation unstable"
                                       : "pelvis below 60 % of its standing height";
  s.steps = controller_->steps();
  for (std::size_t i = 0; i < s.steps.size() && i < lift_measured_.size(); ++i) {
    s.steps[i].lift_cop_measured = lift_measured_[i].first;
    s.steps[i].lift_contact = lift_measured_[i].second;
  }
  s.solver_failures = controller_->solver_failures();
  s.sim_time = unstable_ ? last_time_ : data_->time;  // MuJoCo resets the time when unstable
  s.final_com = state_.com;
  const Eigen::Vector2d lean = TrunkTilt() - standing_tilt_;
  s.unstable = unstable_;
  s.upright = !unstable_ && std::abs(lean.x()) < kUprightTilt &&
              std::abs(lean.y()) < kUprightTilt &&
              state_.com.z() > kUprightHeight * robot_.standing_com_height;
  s.recovered = !s.fell && measured_[0].contact && measured_[1].contact &&
                controller_->phase() == Phase::kBalance && state_.com_vel.norm() < kRestSpeed &&
                s.upright;
  return s;
}

namespace {

// The log's columns: name and how a value is written in log.csv (digits
// after the point; kInt an integer, kPhase and kSide a name; an empty field
// for a value that does not exist then, NaN in the row).
constexpr int kInt = -1, kPhase = -2, kSide = -3;
struct LogColumn {
  const char* name;
  int digits;
};
constexpr LogColumn kLogColumns[] = {
    {"time", 4},         {"com_x", 5},        {"com_y", 5},          {"com_z", 5},
    {"comvel_x", 5},     {"comvel_y", 5},     {"comvel_z", 5},       {"l_x", 4},
    {"l_y", 4},          {"l_z", 4},          {"k_x", 4},            {"k_y", 4},
    {"k_z", 4},          {"cop_x", 5},        {"cop_y", 5},          {"p_trigger_x", 5},
    {"p_trigger_y", 5},  {"p_lift_x", 5},     {"p_lift_y", 5},       {"p_target_x", 5},
    {"p_target_y", 5},   {"left_fx", 3},      {"left_fy", 3},        {"left_fz", 3},
    {"left_cop_x", 5},   {"left_cop_y", 5},   {"right_fx", 3},       {"right_fy", 3},
    {"right_fz", 3},     {"right_cop_x", 5},  {"right_cop_y", 5},    {"phase", kPhase},
    {"swing_foot", kSide}, {"swing_x", 5},    {"swing_y", 5},        {"swing_z", 5},
    {"s_des_x", 5},      {"s_des_y", 5},      {"s_proj_x", 5},       {"s_proj_y", 5},
    {"s_proj_z", 5},     {"push_x", 2},       {"push_y", 2},         {"push_z", 2},
    {"root_residual", 4}, {"ok", kInt},       {"plan_left_fx", 3},   {"plan_left_fz", 3},
    {"plan_left_cop_x", 5}, {"plan_left_cop_y", 5}, {"plan_right_fx", 3}, {"plan_right_fz", 3},
    {"plan_right_cop_x", 5}, {"plan_right_cop_y", 5}, {"ldot_d_x", 3}, {"ldot_d_y", 3},
    {"ldot_d_z", 3},     {"kdot_d_x", 3},     {"kdot_d_y", 3},       {"kdot_d_z", 3},
    {"ldot_a_x", 3},     {"ldot_a_y", 3},     {"ldot_a_z", 3},       {"kdot_a_x", 3},
    {"kdot_a_y", 3},     {"kdot_a_z", 3},     {"trunk_pitch", 5},    {"trunk_roll", 5},
    {"saturated", kInt}, {"left_tilt", 4},    {"right_tilt", 4},     {"left_x", 5},
    {"left_y", 5},       {"left_yaw", 4},     {"right_x", 5},        {"right_y", 5},
    {"right_yaw", 4},    {"swing_target_x", 5}, {"swing_target_y", 5}, {"swing_target_z", 5},
    {"avoidance", kInt}, {"detour", kInt},    {"crossover", kInt},   {"bounds_active", kInt},
};
constexpr int kNumLogColumns = sizeof(kLogColumns) / sizeof(kLogColumns[0]);
constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

// The columns of what mstep's controller decided (its indicators, targets and
// plan), empty when it does not drive the robot; the rest is measured.
const std::vector<int>& ControllerLogColumns() {
  static const std::vector<int> columns = [] {
    constexpr std::string_view kPrefixes[] = {
        "p_trigger", "p_lift", "p_target",  "s_des",        "s_proj",    "root_residual",
        "ok",        "plan_",  "ldot_",     "kdot_",        "saturated", "swing_target",
        "avoidance", "detour", "crossover", "bounds_active"};
    std::vector<int> c;
    for (int i = 0; i < kNumLogColumns; ++i)
      for (std::string_view p : kPrefixes)
        if (std::string_view(kLogColumns[i].name).substr(0, p.size()) == p) {
          c.push_back(i);
          break;
        }
    return c;
  }();
  return columns;
}

}  // namespace

std::vector<std::string> LogColumnNames() {
  std::vector<std::string> names;
  for (const LogColumn& c : kLogColumns) names.emplace_back(c.name);
  return names;
}

void Simulation::OpenLog(const std::string& path) {
  CloseLog();
  log_ = std::fopen(path.c_str(), "w");
  if (!log_) throw Error(path + ": cannot write the log");
  for (int i = 0; i < kNumLogColumns; ++i)
    fmt::print(log_, "{}{}", i ? "," : "", kLogColumns[i].name);
  fmt::print(log_, "\n");
}

void Simulation::CloseLog() {
  if (log_) std::fclose(log_);
  log_ = nullptr;
}

void Simulation::RecordLog(std::size_t reserve_rows, std::size_t max_rows) {
  log_rows_.clear();
  log_max_rows_ = max_rows;
  log_oldest_ = 0;
  // Room for all max_rows at once, up to kLogRoomRows (a minute at 1 ms, 44
  // MB): such a buffer never grows (nor copies itself) in a tick, and the
  // system gives the memory as rows are written. A longer one grows as it fills.
  constexpr std::size_t kLogRoomRows = 65536;
  if (max_rows > 0) reserve_rows = std::max(reserve_rows, std::min(max_rows, kLogRoomRows));
  log_rows_.reserve(reserve_rows * kNumLogColumns);
  record_log_ = true;
}

std::vector<double> Simulation::LogRows() const {
  const auto oldest = log_rows_.begin() + static_cast<std::ptrdiff_t>(log_oldest_ * kNumLogColumns);
  std::vector<double> rows(oldest, log_rows_.end());
  rows.insert(rows.end(), log_rows_.begin(), oldest);
  return rows;
}

Eigen::Matrix3d Simulation::TrunkFrame() const {
  return robot_.TrunkFrame(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
      data_->xmat + 9 * robot_.trunk));
}

Eigen::Vector2d Simulation::TrunkTilt() const { return Tilt(TrunkFrame()); }

void Simulation::FillLogRow(double* row) const {
  const RobotState& s = state_;
  const ControllerTelemetry& t = controller_->telemetry();
  const MomentumOutputs& o = controller_->outputs();
  const MomentumInputs& in = controller_->inputs();
  const bool swinging = t.phase == Phase::kLifting || t.phase == Phase::kLanding;
  const Eigen::Vector3d sw = s.foot(t.swing).position;
  auto opt = [](bool has, double v) { return has ? v : kNone; };
  double* r = row;
  auto put = [&r](std::initializer_list<double> values) {
    for (double v : values) *r++ = v;
  };
  put({s.time, s.com.x(), s.com.y(), s.com.z(), s.com_vel.x(), s.com_vel.y(), s.com_vel.z(),
       s.l.x(), s.l.y(), s.l.z(), s.k.x(), s.k.y(), s.k.z(), cop_.x(), cop_.y(), t.p_trigger.x(),
       t.p_trigger.y(), t.p_lift.x(), t.p_lift.y(), t.p_target.x(), t.p_target.y()});
  for (const MeasuredFoot& f : measured_)
    put({f.force.x(), f.force.y(), f.force.z(), opt(f.contact, f.cop.x()),
         opt(f.contact, f.cop.y())});
  put({static_cast<double>(static_cast<int>(t.phase)),
       swinging || t.phase == Phase::kPreparatory ? static_cast<double>(Index(t.swing)) : kNone,
       opt(swinging, sw.x()), opt(swinging, sw.y()), opt(swinging, sw.z()),
       opt(t.has_step_target, t.s_des.x()), opt(t.has_step_target, t.s_des.y()),
       opt(swinging, t.s_proj.x()), opt(swinging, t.s_proj.y()), opt(swinging, t.s_proj.z()),
       push_force_.x(), push_force_.y(), push_force_.z(), o.root_residual, o.ok ? 1.0 : 0.0});
  for (const FootWrench& fw : o.feet) put({fw.force.x(), fw.force.z(), fw.cop.x(), fw.cop.y()});
  put({in.ldot_d.x(), in.ldot_d.y(), in.ldot_d.z(), in.kdot_d.x(), in.kdot_d.y(), in.kdot_d.z()});
  put({o.hdot_a[0], o.hdot_a[1], o.hdot_a[2], o.hdot_a[3], o.hdot_a[4], o.hdot_a[5]});
  const Eigen::Vector2d tilt = TrunkTilt();
  put({tilt.x(), tilt.y(), static_cast<double>(o.saturated),
       std::acos(std::clamp(s.feet[0].rotation(2, 2), -1.0, 1.0)),
       std::acos(std::clamp(s.feet[1].rotation(2, 2), -1.0, 1.0))});
  for (const FootState& f : s.feet)
    put({f.position.x(), f.position.y(), std::atan2(f.rotation(1, 0), f.rotation(0, 0))});
  put({opt(in.has_swing, in.swing_position_d.x()), opt(in.has_swing, in.swing_position_d.y()),
       opt(in.has_swing, in.swing_position_d.z()), t.avoidance_active ? 1.0 : 0.0,
       t.detour_active ? 1.0 : 0.0, t.crossover ? 1.0 : 0.0, static_cast<double>(o.bounds_active)});
}

void Simulation::WriteLogRow() {
  double row[kNumLogColumns];
  FillLogRow(row);
  if (!drive_)
    for (int i : ControllerLogColumns()) row[i] = kNone;
  if (record_log_) {
    if (log_max_rows_ > 0 && log_rows_.size() == log_max_rows_ * kNumLogColumns) {
      std::copy(row, row + kNumLogColumns, log_rows_.begin() + log_oldest_ * kNumLogColumns);
      log_oldest_ = (log_oldest_ + 1) % log_max_rows_;  // the oldest row overwritten
    } else {
      log_rows_.insert(log_rows_.end(), row, row + kNumLogColumns);
    }
  }
  if (!log_) return;
  fmt::memory_buffer line;
  for (int i = 0; i < kNumLogColumns; ++i) {
    if (i) line.push_back(',');
    const double v = row[i];
    const int digits = kLogColumns[i].digits;
    if (digits == kPhase)
      fmt::format_to(std::back_inserter(line), "{}", PhaseName(static_cast<Phase>(v)));
    else if (std::isnan(v))
      continue;
    else if (digits == kSide)
      fmt::format_to(std::back_inserter(line), "{}", SideName(static_cast<Side>(v)));
    else if (digits == kInt)
      fmt::format_to(std::back_inserter(line), "{:d}", static_cast<int>(v));
    else
      fmt::format_to(std::back_inserter(line), "{:.{}f}", v, digits);
  }
  line.push_back('\n');
  std::fwrite(line.data(), 1, line.size(), log_);
}

void WriteSummaryJson(const RunSummary& s, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write the summary");
  auto vec3 = [](const Eigen::Vector3d& v) {
    return fmt::format("[{:.5f}, {:.5f}, {:.5f}]", v.x(), v.y(), v.z());
  };
  out << "{\n";
  out << fmt::format("  \"fell\": {},\n", s.fell);
  out << "  \"fall_time\": " << (s.fell ? fmt::format("{:.4f}", s.fall_time) : "null") << ",\n";
  out << "  \"fall_reason\": " << (s.fell ? "\"" + s.fall_reason + "\"" : "null") << ",\n";
  out << fmt::format("  \"recovered\": {},\n", s.recovered);
  out << fmt::format("  \"upright\": {},\n", s.upright);
  out << "  \"steps\": [";
  for (std::size_t i = 0; i < s.steps.size(); ++i) {
    const StepRecord& st = s.steps[i];
    out << (i ? ",\n" : "\n")
        << fmt::format(
               "    {{\"foot\": \"{}\", \"lift_time\": {:.4f}, \"land_time\": {}, "
               "\"lift_pos\": [{:.5f}, {:.5f}], \"land_pos\": [{:.5f}, {:.5f}], \"length\": "
               "{:.5f}, \"crossover\": {}}}",
               SideName(st.foot), st.lift_time,
               st.land_time >= 0 ? fmt::format("{:.4f}", st.land_time) : "null", st.lift_pos.x(),
               st.lift_pos.y(), st.land_pos.x(), st.land_pos.y(), st.length, st.crossover);
  }
  out << (s.steps.empty() ? "],\n" : "\n  ],\n");
  out << fmt::format("  \"foot_collisions\": {},\n", s.foot_collisions);
  out << fmt::format("  \"max_com_speed\": {:.5f},\n", s.max_com_speed);
  out << "  \"initial_com\": " << vec3(s.initial_com) << ",\n";
  out << "  \"final_com\": " << vec3(s.final_com) << ",\n";
  out << fmt::format("  \"solver_failures\": {},\n", s.solver_failures);
  out << fmt::format("  \"max_root_residual\": {:.4f},\n", s.max_root_residual);
  out << fmt::format("  \"max_trunk_pitch\": {:.4f},\n", s.max_trunk_pitch);
  out << fmt::format("  \"max_trunk_roll\": {:.4f},\n", s.max_trunk_roll);
  out << fmt::format("  \"max_trunk_tilt\": {:.4f},\n", s.max_trunk_tilt);
  out << fmt::format("  \"min_com_height\": {:.4f},\n", s.min_com_height);
  out << fmt::format("  \"mujoco_warnings\": {},\n", s.mujoco_warnings);
  out << fmt::format("  \"timed_out\": {},\n", s.timed_out);
  out << fmt::format("  \"unstable\": {},\n", s.unstable);
  out << fmt::format("  \"sim_time\": {:.4f},\n", s.sim_time);
  out << fmt::format("  \"wall_time\": {:.4f}\n", s.wall_time);
  out << "}\n";
}

}  // namespace mstep

namespace mstep {

void WriteStepsCsv(const RunSummary& s, const RobotModel& robot, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write the steps");
  out << "step,foot,lift_time,land_time,lift_x,lift_y,land_x,land_y,length,sole_length,"
         "sole_width,left_cop_x,left_cop_y,right_cop_x,right_cop_y,left_cop_measured_x,"
         "left_cop_measured_y,right_cop_measured_x,right_cop_measured_y\n";
  for (int side = 0; side < 2; ++side) {
    const FootModel& f = robot.feet[side];
    const Eigen::Vector2d& p = s.initial_feet[side];
    out << fmt::format("0,{},0,0,{:.5f},{:.5f},{:.5f},{:.5f},0,{},{},,,,,,,,\n",
                       SideName(Side(side)), p.x(), p.y(), p.x(), p.y(), f.length, f.width);
  }
  for (std::size_t i = 0; i < s.steps.size(); ++i) {
    const StepRecord& st = s.steps[i];
    const FootModel& f = robot.foot(st.foot);
    out << fmt::format(
        "{},{},{:.4f},{},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{},{},", i + 1, SideName(st.foot),
        st.lift_time, st.land_time >= 0 ? fmt::format("{:.4f}", st.land_time) : "", st.lift_pos.x(),
        st.lift_pos.y(), st.land_pos.x(), st.land_pos.y(), st.length, f.length, f.width);
    out << fmt::format("{:.5f},{:.5f},{:.5f},{:.5f}", st.lift_cop[0].x(), st.lift_cop[0].y(),
                       st.lift_cop[1].x(), st.lift_cop[1].y());
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector2d& c = st.lift_cop_measured[side];
      out << (st.lift_contact[side] ? fmt::format(",{:.5f},{:.5f}", c.x(), c.y()) : ",,");
    }
    out << "\n";
  }
}

void WriteRunOutputs(const RunSummary& s, const RobotModel& robot, const std::string& dir) {
  WriteSummaryJson(s, dir + "/summary.json");
  WriteStepsCsv(s, robot, dir + "/steps.csv");
}

}  // namespace mstep

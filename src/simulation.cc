#include "mstep/simulation.h"

#include <fmt/format.h>
#include <fmt/os.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <fstream>

namespace mstep {

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kBoxLaunchDistance = 1.0;  // m from the trunk at release
constexpr double kRestSpeed = 0.1;          // CoM speed counted as at rest (m/s)
constexpr double kAfterFall = 0.5;          // simulated after a fall (s)

Eigen::Vector3d Heading(double deg) { return {std::cos(deg * kDeg), std::sin(deg * kDeg), 0.0}; }
}  // namespace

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
  if (!scenario_.options.priority.empty())
    config_.balance_priority = config_.balance_priority_stepping =
        ParsePriority(scenario_.options.priority, "options.priority");
  for (const Push& p : scenario_.pushes)
    if (!p.body.empty() && mj_name2id(robot_.m(), mjOBJ_BODY, p.body.c_str()) < 0)
      throw Error("pushes: body: no body named '" + p.body + "' in the robot");
  Init();
}

void Simulation::Init() {
  const mjModel* m = robot_.m();
  data_.reset(mj_makeData(m));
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
    box_bodies_.push_back(mj_name2id(m, mjOBJ_BODY, ("box" + std::to_string(i)).c_str()));
  box_released_.assign(scenario_.boxes.size(), false);

  leg_of_body_.assign(m->nbody, {false, false});
  for (int side = 0; side < 2; ++side)
    for (int b = robot_.feet[side].body; b > 0 && b != robot_.pelvis; b = m->body_parentid[b])
      leg_of_body_[b][side] = true;
  Reset();
}

void Simulation::Reset() {
  const mjModel* m = robot_.m();
  mj_resetData(m, data_.get());
  for (int i = 0; i < m->nq; ++i) data_->qpos[i] = robot_.default_qpos[i];
  mj_forward(m, data_.get());
  ControlOptions options = controller_->options();
  controller_ = std::make_unique<Controller>(robot_, config_, options);
  box_released_.assign(scenario_.boxes.size(), false);
  summary_ = RunSummary{};
  lift_measured_.clear();
  lift_measured_.reserve(64);
  summary_.initial_com = Eigen::Map<const Eigen::Vector3d>(data_->subtree_com + 3 * robot_.pelvis);
  for (int side = 0; side < 2; ++side) {
    const FootModel& f = robot_.feet[side];
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(data_->xmat +
                                                                           9 * f.body);
    summary_.initial_feet[side] =
        (Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * f.body) + R * f.sole_center).head<2>();
  }
  in_collision_ = false;
  fall_body_ = -1;
  push_force_.setZero();
}

void Simulation::AddPush(const Push& push) { scenario_.pushes.push_back(push); }

void Simulation::ApplyPerturbations() {
  const mjModel* m = robot_.m();
  mjData* d = data_.get();
  const double t = d->time;
  for (int b = 0; b < m->nbody; ++b)
    for (int i = 0; i < 6; ++i) d->xfrc_applied[6 * b + i] = 0;
  push_force_.setZero();
  for (const Push& p : scenario_.pushes) {
    if (t < p.time || t >= p.time + p.duration) continue;
    const int body = p.body.empty() ? robot_.trunk : mj_name2id(m, mjOBJ_BODY, p.body.c_str());
    const Eigen::Vector3d f = p.force * Heading(p.heading_deg);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * body);
    const Eigen::Vector3d at = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * body) + R * p.point;
    const Eigen::Vector3d arm = at - Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * body);
    Eigen::Map<Eigen::Vector3d>(d->xfrc_applied + 6 * body) += f;
    Eigen::Map<Eigen::Vector3d>(d->xfrc_applied + 6 * body + 3) += arm.cross(f);
    push_force_ += f;
  }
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
    for (int side = 0; side < 2; ++side) {
      const int foot = robot_.feet[side].body;
      if (!((b1 == foot && b2 == 0) || (b2 == foot && b1 == 0))) continue;
      double f6[6];
      mj_contactForce(m, d, c, f6);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(con.frame);
      Eigen::Vector3d f = frame.transpose() * Eigen::Vector3d(f6[0], f6[1], f6[2]);
      if (b1 == foot) f = -f;  // the force on the foot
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
    if (other != robot_.feet[0].body && other != robot_.feet[1].body) body = other;
  }
  const bool low = d->xpos[3 * robot_.pelvis + 2] < 0.6 * robot_.standing_pelvis_height;
  if (body >= 0 || low) {
    summary_.fell = true;
    summary_.fall_time = d->time;
    fall_body_ = body;  // the reason is spelled out in Summary(), off the loop
  }
}

void Simulation::Step() {
  const mjModel* m = robot_.m();
  mjData* d = data_.get();
  mj_step1(m, d);
  ComputeRobotState(robot_, d, workspace_.get(), &state_);
  const std::size_t steps_before = controller_->steps().size();
  controller_->Tick(d, state_, d->ctrl);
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
  mj_step2(m, d);
  MeasureContacts();
  DetectFall();
  summary_.max_com_speed = std::max(summary_.max_com_speed, state_.com_vel.norm());
  summary_.max_root_residual =
      std::max(summary_.max_root_residual, controller_->outputs().root_residual);
  if (log_) WriteLogRow();
}

RunSummary Simulation::Run() {
  const auto start = std::chrono::steady_clock::now();
  while (data_->time < scenario_.sim_time - 1e-9) {
    Step();
    if (summary_.fell && data_->time > summary_.fall_time + kAfterFall) break;
  }
  RunSummary s = Summary();
  s.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

RunSummary Simulation::Summary() const {
  RunSummary s = summary_;
  if (s.fell)
    s.fall_reason = fall_body_ >= 0 ? std::string(mj_id2name(robot_.m(), mjOBJ_BODY, fall_body_)) +
                                          " touched the ground"
                                    : "pelvis below 60 % of its standing height";
  s.steps = controller_->steps();
  for (std::size_t i = 0; i < s.steps.size() && i < lift_measured_.size(); ++i) {
    s.steps[i].lift_cop_measured = lift_measured_[i].first;
    s.steps[i].lift_contact = lift_measured_[i].second;
  }
  s.solver_failures = controller_->solver_failures();
  s.sim_time = data_->time;
  s.final_com = state_.com;
  s.recovered = !s.fell && measured_[0].contact && measured_[1].contact &&
                controller_->phase() == Phase::kBalance && state_.com_vel.norm() < kRestSpeed;
  return s;
}

void Simulation::OpenLog(const std::string& path) {
  CloseLog();
  log_ = std::fopen(path.c_str(), "w");
  if (!log_) throw Error(path + ": cannot write the log");
  fmt::print(log_,
             "time,com_x,com_y,com_z,comvel_x,comvel_y,comvel_z,l_x,l_y,l_z,k_x,k_y,k_z,"
             "cop_x,cop_y,p_trigger_x,p_trigger_y,p_lift_x,p_lift_y,p_target_x,p_target_y,"
             "left_fx,left_fy,left_fz,left_cop_x,left_cop_y,"
             "right_fx,right_fy,right_fz,right_cop_x,right_cop_y,"
             "phase,swing_foot,swing_x,swing_y,swing_z,s_des_x,s_des_y,"
             "s_proj_x,s_proj_y,s_proj_z,push_x,push_y,push_z,root_residual,ok,"
             "plan_left_fx,plan_left_fz,plan_left_cop_x,plan_left_cop_y,"
             "plan_right_fx,plan_right_fz,plan_right_cop_x,plan_right_cop_y,"
             "ldot_d_x,ldot_d_y,ldot_d_z,kdot_d_x,kdot_d_y,kdot_d_z,"
             "ldot_a_x,ldot_a_y,ldot_a_z,kdot_a_x,kdot_a_y,kdot_a_z,trunk_pitch,trunk_roll,"
             "saturated,left_tilt,right_tilt,left_x,left_y,left_yaw,right_x,right_y,right_yaw,"
             "swing_target_x,swing_target_y,swing_target_z,avoidance,detour,crossover\n");
}

void Simulation::CloseLog() {
  if (log_) std::fclose(log_);
  log_ = nullptr;
}

Eigen::Vector2d Simulation::TrunkTilt() const {
  const double* R = data_->xmat + 9 * robot_.trunk;  // row-major; column 2 is the trunk's z
  return {std::atan2(R[2], R[8]), std::atan2(-R[5], R[8])};
}

void Simulation::WriteLogRow() {
  const RobotState& s = state_;
  const ControllerTelemetry& t = controller_->telemetry();
  const MeasuredFoot& lf = measured_[0];
  const MeasuredFoot& rf = measured_[1];
  const bool swinging = t.phase == Phase::kLifting || t.phase == Phase::kLanding;
  const Eigen::Vector3d sw = s.foot(t.swing).position;
  auto opt = [&](bool has, double v) { return has ? fmt::format("{:.5f}", v) : std::string(); };
  fmt::print(log_,
             "{:.4f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.4f},{:.4f},{:.4f},{:.4f},"
             "{:.4f},{:.4f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},",
             s.time, s.com.x(), s.com.y(), s.com.z(), s.com_vel.x(), s.com_vel.y(), s.com_vel.z(),
             s.l.x(), s.l.y(), s.l.z(), s.k.x(), s.k.y(), s.k.z(), cop_.x(), cop_.y(),
             t.p_trigger.x(), t.p_trigger.y(), t.p_lift.x(), t.p_lift.y(), t.p_target.x(),
             t.p_target.y());
  fmt::print(log_, "{:.3f},{:.3f},{:.3f},{},{},{:.3f},{:.3f},{:.3f},{},{},", lf.force.x(),
             lf.force.y(), lf.force.z(), opt(lf.contact, lf.cop.x()), opt(lf.contact, lf.cop.y()),
             rf.force.x(), rf.force.y(), rf.force.z(), opt(rf.contact, rf.cop.x()),
             opt(rf.contact, rf.cop.y()));
  fmt::print(
      log_, "{},{},{},{},{},{},{},{},{},{},{:.2f},{:.2f},{:.2f},{:.4f},{:d},", PhaseName(t.phase),
      swinging || t.phase == Phase::kPreparatory ? SideName(t.swing) : "", opt(swinging, sw.x()),
      opt(swinging, sw.y()), opt(swinging, sw.z()), opt(t.has_step_target, t.s_des.x()),
      opt(t.has_step_target, t.s_des.y()), opt(swinging, t.s_proj.x()), opt(swinging, t.s_proj.y()),
      opt(swinging, t.s_proj.z()), push_force_.x(), push_force_.y(), push_force_.z(),
      controller_->outputs().root_residual, controller_->outputs().ok ? 1 : 0);
  const MomentumOutputs& o = controller_->outputs();
  const MomentumInputs& in = controller_->inputs();
  for (const FootWrench& fw : o.feet)
    fmt::print(log_, "{:.3f},{:.3f},{:.5f},{:.5f},", fw.force.x(), fw.force.z(), fw.cop.x(),
               fw.cop.y());
  fmt::print(log_, "{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},", in.ldot_d.x(), in.ldot_d.y(),
             in.ldot_d.z(), in.kdot_d.x(), in.kdot_d.y(), in.kdot_d.z());
  fmt::print(log_, "{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},", o.hdot_a[0], o.hdot_a[1],
             o.hdot_a[2], o.hdot_a[3], o.hdot_a[4], o.hdot_a[5]);
  const Eigen::Vector2d tilt = TrunkTilt();
  fmt::print(log_, "{:.5f},{:.5f},{},{:.4f},{:.4f},", tilt.x(), tilt.y(), o.saturated,
             std::acos(std::clamp(s.feet[0].rotation(2, 2), -1.0, 1.0)),
             std::acos(std::clamp(s.feet[1].rotation(2, 2), -1.0, 1.0)));
  for (const FootState& f : s.feet)
    fmt::print(log_, "{:.5f},{:.5f},{:.4f},", f.position.x(), f.position.y(),
               std::atan2(f.rotation(1, 0), f.rotation(0, 0)));
  const bool has_swing_target = in.has_swing;
  fmt::print(log_, "{},{},{},{:d},{:d},{:d}\n", opt(has_swing_target, in.swing_position_d.x()),
             opt(has_swing_target, in.swing_position_d.y()),
             opt(has_swing_target, in.swing_position_d.z()), t.avoidance_active ? 1 : 0,
             t.detour_active ? 1 : 0, t.crossover ? 1 : 0);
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
  out << "  \"steps\": [";
  for (std::size_t i = 0; i < s.steps.size(); ++i) {
    const StepRecord& st = s.steps[i];
    out << (i ? ",\n" : "\n")
        << fmt::format(
               "    {{\"foot\": \"{}\", \"lift_time\": {:.4f}, \"land_time\": {}, "
               "\"lift_pos\": [{:.5f}, {:.5f}], \"land_pos\": [{:.5f}, {:.5f}], \"length\": "
               "{:.5f}}}",
               SideName(st.foot), st.lift_time,
               st.land_time >= 0 ? fmt::format("{:.4f}", st.land_time) : "null", st.lift_pos.x(),
               st.lift_pos.y(), st.land_pos.x(), st.land_pos.y(), st.length);
  }
  out << (s.steps.empty() ? "],\n" : "\n  ],\n");
  out << fmt::format("  \"foot_collisions\": {},\n", s.foot_collisions);
  out << fmt::format("  \"max_com_speed\": {:.5f},\n", s.max_com_speed);
  out << "  \"initial_com\": " << vec3(s.initial_com) << ",\n";
  out << "  \"final_com\": " << vec3(s.final_com) << ",\n";
  out << fmt::format("  \"solver_failures\": {},\n", s.solver_failures);
  out << fmt::format("  \"max_root_residual\": {:.4f},\n", s.max_root_residual);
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

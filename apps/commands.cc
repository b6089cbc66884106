#include "commands.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "mstep/envelope.h"
#include "mstep/reach.h"
#include "mstep/render.h"
#include "mstep/simulation.h"

namespace mstep {
namespace fs = std::filesystem;

// Runs a scenario and writes DIR/{summary.json, log.csv, scenario.yaml, controller.yaml}.
void MakeFolder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
  if (!fs::is_directory(dir)) throw Error(dir + ": expected an output folder, got a file");
  // Written to before anything runs, so that a folder nothing can be written
  // in (a read-only file system, /proc) is said at once and as such.
  const std::string probe = fmt::format("{}/.mstep-write-{}", dir, getpid());
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (!f) throw Error(dir + ": cannot write in the output folder: " + std::strerror(errno));
  std::fclose(f);
  std::remove(probe.c_str());
}

void WriteScenarioFiles(const Simulation& sim, const std::string& out_dir) {
  std::ofstream(out_dir + "/scenario.yaml") << ToYaml(sim.scenario());
  std::ofstream(out_dir + "/controller.yaml") << ToYaml(sim.config());
}

RunSummary RunToFolder(const Scenario& scenario, const std::string& out_dir) {
  MakeFolder(out_dir);
  Simulation sim(scenario);
  WriteScenarioFiles(sim, out_dir);
  sim.OpenLog(out_dir + "/log.csv");
  const RunSummary s = sim.Run();
  sim.CloseLog();
  WriteRunOutputs(s, sim.robot(), out_dir);
  return s;
}

int RunScenario(const Scenario& scenario, const std::string& out_dir) {
  const RunSummary s = RunToFolder(scenario, out_dir);
  fmt::print("{}: {} after {:.2f} s simulated, {} step(s), max CoM speed {:.2f} m/s\n", out_dir,
             s.fell ? fmt::format("fell at {:.2f} s ({})", s.fall_time, s.fall_reason)
                    : (s.recovered ? "recovered" : "standing, not yet at rest"),
             s.sim_time, s.steps.size(), s.max_com_speed);
  for (const StepRecord& st : s.steps)
    if (st.land_time < 0)
      fmt::print("  step {:5s} lift {:.3f} s  still in the air at the end\n", SideName(st.foot),
                 st.lift_time);
    else
      fmt::print("  step {:5s} lift {:.3f} s  land {:.3f} s  length {:.3f} m\n", SideName(st.foot),
                 st.lift_time, st.land_time, st.length);
  fmt::print("results in {}/summary.json and {}/log.csv\n", out_dir, out_dir);
  return 0;
}

std::string DescribeRobotModel(const RobotModel& robot) {
  const mjModel* m = robot.m();
  MjDataPtr d(mj_makeData(m));
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = robot.default_qpos[i];
  mj_forward(m, d.get());
  double top = 0;
  for (int g = 0; g < m->ngeom; ++g)
    if (m->body_rootid[m->geom_bodyid[g]] == robot.pelvis)
      top = std::max(top, d->geom_xpos[3 * g + 2] + m->geom_rbound[g]);
  auto body = [&](int b) { return std::string(mj_id2name(m, mjOBJ_BODY, b)); };
  auto dof_joint = [&](int dof) {
    const char* n = mj_id2name(m, mjOBJ_JOINT, m->dof_jntid[dof]);
    return n ? std::string(n) : "#" + std::to_string(m->dof_jntid[dof]);
  };
  std::string out;
  out += fmt::format(
      "robot: {}\nmjcf: {}{}\n", robot.description_path, robot.mjcf_path,
      robot.floor_added ? " (it has no floor: mstep adds one)"
      : robot.floor_moved != 0.0
          ? fmt::format(" (its floor is at z = {:.3f} m: mstep moves the world {:.3f} m "
                        "up, to bring it to z = 0)",
                        -robot.floor_moved, robot.floor_moved)
          : "");
  out += fmt::format("mass: {:.2f} kg\nheight: {:.3f} m (top of its highest geom, standing)\n",
                     robot.mass, top);
  out += fmt::format("standing CoM height: {:.3f} m\nnq: {}  nv: {}  nu: {}\n",
                     robot.standing_com_height, m->nq, robot.nv(), m->nu);
  out += fmt::format("timestep: {:g} s\n", m->opt.timestep);
  out += fmt::format("pelvis: {} (free joint)\ntrunk: {}\n", body(robot.pelvis), body(robot.trunk));
  // Frames other than x forward, z up, and a robot turned to face +x.
  auto axes = [](const Eigen::Matrix3d& a) {
    auto axis = [](const Eigen::Vector3d& v) {
      int k = 0;
      v.cwiseAbs().maxCoeff(&k);
      return fmt::format("{}{}", v[k] < 0 ? "-" : "+", "xyz"[k]);
    };
    return fmt::format("forward its {}, left its {}, up its {}", axis(a.col(0)), axis(a.col(1)),
                       axis(a.col(2)));
  };
  if (robot.pelvis_axes != Eigen::Matrix3d::Identity())
    out += fmt::format("pelvis frame: {}\n", axes(robot.pelvis_axes));
  if (robot.trunk_axes != Eigen::Matrix3d::Identity())
    out += fmt::format("trunk frame: {}\n", axes(robot.trunk_axes));
  if (robot.stood_up != 0.0)
    out += fmt::format(
        "stood up: it lies in the model's pose, turned {:.1f}° about the pelvis to bring its "
        "frame's axis nearest the line from its feet to its pelvis vertical\n",
        robot.stood_up * 180.0 / M_PI);
  if (robot.turned != 0.0)
    out += fmt::format(
        "turned {:.1f}° about the vertical to face +x (forward, from its feet, as pushes' headings "
        "take it)\n",
        robot.turned * 180.0 / M_PI);
  out += fmt::format("standing pose: {}\n", robot.default_pose_source);
  for (int side = 0; side < 2; ++side) {
    const FootModel& f = robot.feet[side];
    std::string bodies;
    for (int b : f.bodies)
      if (b != f.body) bodies += ", " + body(b);
    out += fmt::format(
        "{} foot: {}{}, sole {:.3f} x {:.3f} m centred at ({:.3f}, {:.3f}, {:.3f}) in its frame, "
        "shank radius {:.3f} m\n",
        SideName(Side(side)), f.body_name, bodies.empty() ? "" : " (with" + bodies.substr(1) + ")",
        f.length, f.width, f.sole_center.x(), f.sole_center.y(), f.sole_center.z(), f.shank_radius);
    out += fmt::format(
        "  sole {}{}\n", f.sole_source,
        f.sole_rotation.isIdentity() ? "" : "; the foot frame is rotated from the sole's");
    out += fmt::format("  knee: {}\n", robot.knee_dofs[side] >= 0 ? dof_joint(robot.knee_dofs[side])
                                                                  : std::string("not found"));
    std::string roll;
    for (int dof : f.ankle_roll_dofs) roll += (roll.empty() ? "" : ", ") + dof_joint(dof);
    out += "  ankle roll: " + (roll.empty() ? std::string("none") : roll) + "\n";
    // Where the ankle's motors hold the CoP with the robot's whole weight on
    // this sole (contact.ankle_cop_limit plans within it).
    const double weight = robot.mass * std::abs(m->opt.gravity[2]);
    const SoleRange hold = PlannedSole(f, 0.0, weight);
    auto range = [](double lo, double hi, double half) {
      return std::abs(lo + half) < 5e-4 && std::abs(hi - half) < 5e-4
                 ? std::string("the whole sole")
                 : fmt::format("{:.3f} to {:.3f} m of the sole's {:.3f} to {:.3f}", lo, hi, -half,
                               half);
    };
    out += fmt::format(
        "  ankle's hold on the CoP, the whole weight on this sole: along it {}; across it {}\n",
        range(hold.lo.x(), hold.hi.x(), 0.5 * f.length),
        range(hold.lo.y(), hold.hi.y(), 0.5 * f.width));
    if (!f.toe_dofs.empty()) {
      // Each toe joint once, and the bodies they turn that are not the foot's.
      std::string toes, unnamed;
      for (int dof : f.toe_dofs) {
        if (dof != f.toe_dofs[0] && m->dof_jntid[dof] == m->dof_jntid[dof - 1]) continue;
        toes += (toes.empty() ? "" : ", ") + dof_joint(dof);
        const int b = m->dof_bodyid[dof];
        if (std::find(f.bodies.begin(), f.bodies.end(), b) == f.bodies.end())
          unnamed += (unnamed.empty() ? "" : ", ") + body(b);
      }
      out += "  toes: " + toes + " (the foot body carries them: held at the standing pose)\n";
      if (!unnamed.empty())
        out += fmt::format(
            "warning: {} carried by {} on a joint but not among feet.{}.bodies: its contact with "
            "the ground is not the foot's, and is taken for a fall\n",
            unnamed, f.body_name, SideName(Side(side)));
    }
  }
  if (robot.feet[0].ankle_roll_dofs.empty() || robot.feet[1].ankle_roll_dofs.empty())
    out +=
        "  no joint below a knee rolls its sole (a pitch-only ankle): the sole lies flat only with "
        "the leg upright in the frontal plane, and on that foot alone the CoP cannot move across "
        "the sole, so sideways stepping gains little over standing (docs/robots.md, the H1); "
        "stepping.upright_leg_landing lands its steps flat\n";
  out += fmt::format("leg length: {:.3f} m (hip joint to sole, straight)\nhip height: {:.3f} m\n",
                     robot.leg_length, robot.standing_hip_height);
  out += fmt::format("hip width: {:.3f} m between the hip joints\n", robot.hip_width);
  out += fmt::format("stance: {:.3f} m between the soles' centres\n", robot.default_stance.norm());
  // How far each sole reaches sideways with the pelvis level: whether the
  // legs can cross, as the paper's step for a sideways push asks.
  const std::array<SoleReach, 2> reach = LateralSoleReach(robot);
  out += fmt::format(
      "sole reach, the pelvis and the other leg as they stand: left {:+.3f} m across the right "
      "sole's centre and {:.3f} m out from it, right {:+.3f} m across the left's and {:.3f} m "
      "out\n",
      reach[0].across, reach[0].outward, reach[1].across, reach[1].outward);
  if (reach[0].across <= 0 && reach[1].across <= 0)
    out +=
        "  neither sole gets past the other's centre with the pelvis level: a crossover (the "
        "paper's step for a sideways push) needs the pelvis to roll, and sideways stepping gains "
        "little over standing (docs/robots.md, what the legs allow sideways)\n";
  std::string upper;
  for (int j = 0; j < m->njnt; ++j) {
    const int dof = m->jnt_dofadr[j];
    if (std::find(robot.upper_body_dofs.begin(), robot.upper_body_dofs.end(), dof) !=
        robot.upper_body_dofs.end())
      upper += (upper.empty() ? "" : ", ") + std::string(mj_id2name(m, mjOBJ_JOINT, j));
  }
  out += fmt::format("upper body: {} ({} dofs)\n", upper.empty() ? "none" : upper,
                     robot.upper_body_dofs.size());
  if (!robot.waist_joints.empty())
    out += fmt::format("waist: {} (between the pelvis and the legs: the upper body turns on it)\n",
                       fmt::join(robot.waist_joints, ", "));
  double lo = 1e300, hi = 0;
  for (int j = 6; j < robot.nv(); ++j) {
    if (robot.torque_limit[j] == 0) continue;
    lo = std::min(lo, robot.torque_limit[j]);
    hi = std::max(hi, robot.torque_limit[j]);
  }
  out += fmt::format(
      "actuators: {} motors, one per actuated dof; torque limits {:g} to {:g} N m{}\n", m->nu, lo,
      hi,
      robot.torque_capped > 0
          ? fmt::format(" ({} lowered to the description's max_torque or joint_max_torque)",
                        robot.torque_capped)
          : "");
  // How fast the legs can move: a motor at its limit turns its joint no
  // faster than the speed at which the joint's damping takes all its torque.
  // The robots that recover twice standing by stepping swing their hips and
  // knees at up to 3.5 to 6 radians in their pendulum time sqrt(z/g)
  // (humanoid56 170 N, the G1 100 N, the H1 170 N, all forward); a joint
  // capped below 2 is warned of (the hips' and the knee's: a joint below
  // the knee turns the foot, not the swing).
  const double pendulum_time = std::sqrt(robot.standing_com_height / mju_norm3(m->opt.gravity));
  constexpr double kStepSwing = 2.0;  // rad in the pendulum time
  int slowest = -1;
  std::string slow;
  for (int side = 0; side < 2; ++side) {
    const FootModel& f = robot.feet[side];
    const int knee = robot.knee_dofs[side] >= 0 ? m->dof_bodyid[robot.knee_dofs[side]] : -1;
    auto below_knee = [&](int dof) {
      for (int b = m->dof_bodyid[dof]; knee >= 0 && b > 0; b = m->body_parentid[b])
        if (m->body_parentid[b] == knee) return true;
      return false;
    };
    for (int dof : f.leg_dofs) {
      const double v = robot.damped_speed_limit[dof];
      if (slowest < 0 || v < robot.damped_speed_limit[slowest]) slowest = dof;
      const bool next_joint = dof == f.leg_dofs[0] || m->dof_jntid[dof] != m->dof_jntid[dof - 1];
      if (v * pendulum_time < kStepSwing && next_joint && !below_knee(dof))
        slow += fmt::format("{}{} {:.2f}", slow.empty() ? "" : ", ", dof_joint(dof), v);
    }
  }
  if (slowest < 0 || !std::isfinite(robot.damped_speed_limit[slowest]))
    out += "leg joints' speed: no damping slows them\n";
  else
    out += fmt::format(
        "leg joints' speed: at most {:.2f} rad/s for {}, whose damping ({:g} N m s/rad) then takes "
        "its whole torque limit ({:g} N m)\n",
        robot.damped_speed_limit[slowest], dof_joint(slowest), m->dof_damping[slowest],
        robot.torque_limit[slowest]);
  if (!slow.empty())
    out += fmt::format(
        "warning: hip and knee joints whose damping takes their whole torque limit below {:g} rad "
        "in the robot's pendulum time sqrt(z/g) = {:.3f} s ({:.2f} rad/s): {} rad/s; their "
        "motors turn them no faster, and the steps that recover twice standing swing hips and "
        "knees at 3.5 to 6 rad in that time (docs/robots.md, the Apollo and the OP3)\n",
        kStepSwing, pendulum_time, kStepSwing / pendulum_time, slow);
  if (!robot.converted_actuators.empty()) {
    out += fmt::format("converted to torque motors: {}\n", robot.converted_actuators.size());
    for (const std::string& a : robot.converted_actuators) out += "  " + a + "\n";
  }
  for (const std::string& j : robot.unactuated_joints)
    out += fmt::format(
        "warning: joint {} has no actuator (on some dof): it stays passive (planned at zero "
        "torque)\n",
        j);
  for (const std::string& e : robot.equality_constraints)
    out += fmt::format(
        "warning: equality constraint {} acts on the robot: MuJoCo enforces it, the controller "
        "plans without it (as a tree)\n",
        e);
  return out;
}

std::string CheckReport(const RobotModel& robot) {
  std::string out = DescribeRobotModel(robot);
  // The stepping lengths and times the gains file gives this robot.
  const std::string gains = DefaultControllerPath();
  for (const auto& [key, value] : robot.controller_overrides)
    out += fmt::format("gain of its own (the description's controller:): {} {}\n", key, value);
  const ControllerConfig config =
      WithOverrides(LoadControllerConfig(gains), robot.controller_overrides,
                    robot.description_path + ": controller");
  const StepLengths l = ScaleStepLengths(config.stepping, LengthsOf(robot));
  out += fmt::format(
      "stepping lengths ({}): alpha {:.3f} m, min step width {:.3f} m, crossover depth "
      "{:.3f} m, crossover reach {:.3f} m, max step length {:.3f} m, l0 {:.3f} m, ld {:.3f} m, "
      "lift clearance {:.3f} m, swing clearance {:.3f} m, landing depth {:.3f} m, touchdown depth "
      "{:.3f} m\n",
      fs::path(gains).filename().string(), l.alpha, l.min_step_width, l.crossover_depth,
      l.crossover_reach, l.max_step_length, l.l0, l.ld, l.lift_clearance, l.swing_clearance,
      l.landing_depth, l.touchdown_depth);
  const ControllerConfig timed = ScaleTimes(config, robot.standing_com_height);
  out += fmt::format(
      "time scale ({}): {:.3f} (standing CoM {:.3f} m against reference_com_height {:.3f} m): "
      "max lift time {:.3f} s, max landing time {:.3f} s, recovery time {:.3f} s, swing kp "
      "{:.0f} 1/s², gamma_lp {:.0f} 1/s²\n",
      fs::path(gains).filename().string(), TimeScale(config, robot.standing_com_height),
      robot.standing_com_height, config.reference_com_height, timed.stepping.max_lift_time,
      timed.stepping.max_landing_time, timed.stepping.recovery_time, timed.tasks.swing_kp,
      timed.momentum.gamma_lp.x());
  // The plan's friction pyramid is the gains file's, not the floor's: the
  // G1's soles have 0.6, and planning with 0.6 recovered 166 of its 264
  // compass pushes against 182 with the default 0.8 (docs/robots.md).
  if (robot.sole_friction >= 0)
    out += fmt::format(
        "friction: the soles' on the floor {:g} (the MJCF's geoms, pairs and priorities); the "
        "plan's contact.friction ({}) {:g}\n",
        robot.sole_friction, fs::path(gains).filename().string(), config.contact.friction);
  for (const FootModel& f : robot.feet)
    for (std::size_t k = 0; k < f.toe_dofs.size(); ++k) {
      const int dof = f.toe_dofs[k];
      const ToeServo servo = ToeServoGains(robot, f, k, timed.tasks);
      const std::string joint = mj_id2name(robot.m(), mjOBJ_JOINT, robot.m()->dof_jntid[dof]);
      out +=
          fmt::format("toe servo ({}): {} {:.4g} N m/rad, {:.3g} N m s/rad\n",
                      fs::path(gains).filename().string(), joint, servo.stiffness, servo.damping);
      if (servo.stiffness < servo.load_stiffness)
        out += fmt::format(
            "warning: {}'s inertia ({:.3g}, with its armature) keeps its servo stable at the "
            "{:g} s time step only up to {:.4g} N m/rad, under the {:.4g} that holds the robot's "
            "weight at its lever ({:.3f} m) within toe_give ({:g} rad): under load the toe bends, "
            "and the sole is not the rigid one the plan takes (the armature of its motor, the "
            "reflected inertia, raises it)\n",
            joint, f.toe_inertia[k], robot.m()->opt.timestep, servo.stiffness, servo.load_stiffness,
            f.toe_lever[k], timed.tasks.toe_give);
    }
  return out;
}

std::string StandPoseText(const RobotModel& robot, const Eigen::VectorXd& qpos, double knee_bend,
                          bool yaml) {
  std::string values;
  for (int i = 0; i < qpos.size(); ++i) values += fmt::format("{}{}", i ? " " : "", qpos[i]);
  if (yaml) {
    std::string list = values;
    for (char& c : list)
      if (c == ' ') c = ',';
    return fmt::format(
        "# mstep stand-pose {}: soles flat on the floor, CoM over their middle, knees bent {:g} "
        "rad.\n# Name this file in the description: stand_pose: FILE\nrobot: {}\nknee_bend: "
        "{:g}\nqpos: [{}]\n",
        robot.description_path, knee_bend, robot.description_path, knee_bend, list);
  }
  return fmt::format(
      "<!-- mstep stand-pose {}: soles flat on the floor, CoM over their middle, knees bent {:g} "
      "rad. Put it in the MJCF and name it in the description: default_pose_key: mstep_stand -->\n"
      "<keyframe>\n  <key name=\"mstep_stand\" qpos=\"{}\"/>\n</keyframe>\n",
      robot.description_path, knee_bend, values);
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw Error(what);
}

// Runs gnuplot on one of plots/*.gp for the folder, as PNG and SVG.
void Gnuplot(const std::string& script, const std::string& dir, const std::string& vars) {
  const std::string path = DataDir() + "/plots/" + script + ".gp";
  Require(fs::exists(path), "plot: " + path + ": file not found");
  // A gnuplot string: single quotes, a quote in it doubled.
  std::string dir_string = "'";
  for (char c : dir) dir_string += c == '\'' ? std::string("''") : std::string(1, c);
  dir_string += "'";
  for (const char* ext : {"png", "svg"}) {
    const std::string cmd = fmt::format(
        "gnuplot -e {} {} 2>&1",
        ShellQuote(fmt::format("dir={}; ext='{}'; {}", dir_string, ext, vars)), ShellQuote(path));
    std::FILE* p = popen(cmd.c_str(), "r");
    Require(p != nullptr, "plot: cannot run gnuplot");
    std::string output;
    char buf[512];
    while (std::fgets(buf, sizeof(buf), p)) output += buf;
    const int status = pclose(p);
    // gnuplot's error is its last line (before it: the line it failed on, and warnings).
    std::string last;
    std::istringstream lines(output);
    for (std::string line; std::getline(lines, line);)
      if (line.find_first_not_of(" \t^") != std::string::npos) last = line;
    Require(status == 0, fmt::format("plot: gnuplot failed on {} for {}: {}", script, dir, last));
  }
}

// mstep plot DIR: the figures of a run folder.
int PlotRun(const std::string& dir) {
  for (const char* f : {"log.csv", "steps.csv"})
    Require(fs::exists(dir + "/" + f),
            "plot: " + dir + "/" + f + ": file not found (run mstep run or push first)");
  Gnuplot("fig12", dir);
  // The indicators' gains in cop's legend, as the run ran them: its
  // controller.yaml scaled to its robot's size (ScaleTimes, as the controller
  // does). Without the two files, or where they no longer load, plain names.
  std::string gains;
  try {
    const Scenario run = LoadScenario(dir + "/scenario.yaml");
    const RobotModel robot = LoadRobot(run.robot);
    const SteppingConfig c =
        ScaleTimes(LoadControllerConfig(dir + "/controller.yaml"), robot.standing_com_height)
            .stepping;
    auto pair = [](const IndicatorGains& g) {
      return fmt::format("({:.3g},{:.3g})", g.d_l, g.d_k);
    };
    gains = fmt::format(
        "trigger_title='trigger {}'; lift_title='lift {}'; target_title='target {}'",
        pair(c.trigger), pair(c.lift),
        c.target_indicator == StepIndicator::kCapturePoint ? "(capture point)" : pair(c.target));
  } catch (const Error&) {
    gains.clear();
  }
  Gnuplot("cop", dir, gains);
  Gnuplot("lift_cop", dir);
  fmt::print(
      "{}: fig12 (CoM from the top, swing foot), cop (CoP, indicators, momentum), lift_cop "
      "(CoP at lift), as PNG and SVG\n",
      dir);
  return 0;
}

std::string EnvelopePlotVars(const EnvelopeSpec& spec, const std::vector<EnvelopeLimit>& limits) {
  auto has = [&](bool mode) {
    return std::find(spec.stepping.begin(), spec.stepping.end(), mode) != spec.stepping.end();
  };
  double top = 0;  // the largest limit; 0 where nothing was recovered
  for (const EnvelopeLimit& l : limits) top = std::max({top, l.stepping, l.postural});
  return fmt::format("has_stepping={:d}; has_postural={:d}; top={:g}", has(true), has(false), top);
}

namespace {
// `gain` in place of any earlier one of its key, and applied last.
void SetGainLast(std::pair<std::string, std::string> gain,
                 std::vector<std::pair<std::string, std::string>>* gains) {
  gains->erase(std::remove_if(gains->begin(), gains->end(),
                              [&](const auto& g) { return g.first == gain.first; }),
               gains->end());
  gains->push_back(std::move(gain));
}
}  // namespace

std::vector<std::pair<std::string, std::string>> ParseGainSettings(
    const std::vector<std::string>& settings, const std::string& what) {
  std::vector<std::pair<std::string, std::string>> gains;
  for (const std::string& text : settings) {
    const std::size_t eq = text.find('=');
    Require(eq != std::string::npos && eq > 0 && eq + 1 < text.size(),
            what + ": expected KEY=VALUE (e.g. stepping.leg_use=1.0), got '" + text + "'");
    // A key given twice: the last one given, once (a saved scenario holds each key once).
    SetGainLast({text.substr(0, eq), text.substr(eq + 1)}, &gains);
  }
  WithOverrides(ControllerConfig{}, gains, what);  // known keys, valid values
  return gains;
}

void ApplyScenarioOverrides(const ScenarioOverrides& o, const std::string& command, Scenario* s) {
  for (auto [flag, key, given, file] :
       {std::tuple{"--robot", "robot", &o.robot, &s->robot},
        {"--controller", "controller", &o.controller, &s->controller}}) {
    if (given->empty()) {
      CheckFile(*file, s->source + ": " + key);
    } else {
      CheckFile(*given, command + ": " + flag);  // named as given
      *file = fs::absolute(*given).lexically_normal().string();
    }
  }
  for (auto& gain : ParseGainSettings(o.set, command + ": --set"))
    SetGainLast(std::move(gain), &s->gains);
}

namespace {
EnvelopeRunner& RaySweepRunner() {
  static EnvelopeRunner runner;
  return runner;
}
}  // namespace

void SetRaySweepRunner(EnvelopeRunner runner) { RaySweepRunner() = std::move(runner); }

const EnvelopeRunner& RaySweepRunnerFor(const std::string& what) {
  Require(static_cast<bool>(RaySweepRunner()),
          what +
              ": expected the mstep command that pip installs, with Ray (pip install "
              "'mstep[cluster]'); this one runs sweeps on its own threads only");
  return RaySweepRunner();
}

// mstep sweep: pushes over headings x forces x start times x durations; the
// envelope, and for one heading the first step's length against the force.
double Sweep(const SweepOptions& o, const std::string& dir) {
  EnvelopeSpec spec;
  spec.headings_deg =
      o.headings.empty() ? std::vector<double>{o.heading} : ParseNumberList(o.headings, "sweep: --headings");
  spec.forces = ParseNumberList(o.forces, "sweep: --forces");
  Require(spec.forces.front() >= 0, "sweep: --forces: expected forces >= 0, got '" + o.forces + "'");
  spec.start_times = ParseNumberList(o.times, "sweep: --times");
  spec.durations = o.durations.empty() ? std::vector<double>{o.duration}
                                       : ParseNumberList(o.durations, "sweep: --durations");
  spec.stepping = o.both ? std::vector<bool>{true, false} : std::vector<bool>{o.stepping};
  spec.robot = o.robot;
  spec.controller = o.controller;
  spec.gains = ParseGainSettings(o.set, "sweep: --set");
  spec.sim_time = o.sim_time;
  spec.workers = o.workers;
  MakeFolder(dir);
  const bool one_heading = spec.headings_deg.size() == 1;
  // Progress: rewritten in place on a terminal; in a log, a line at every
  // tenth of the sweep. The count is sampled, so a line is due once the count
  // has crossed the next step.
  const bool terminal = isatty(fileno(stderr)) != 0;
  int shown = 0;
  auto progress = [&](int done, int total) {
    if (o.quiet || one_heading || done <= shown) return;
    const int step = terminal ? 20 : std::max(1, total / 10);
    if (done != total && done / step == shown / step) return;
    shown = done;
    if (terminal)
      fmt::print(stderr, "\rsweep: {}/{} pushes{}", done, total, done == total ? "\n" : "");
    else
      fmt::print(stderr, "sweep: {}/{} pushes\n", done, total);
  };
  const std::vector<EnvelopeRun> runs =
      o.ray ? RaySweepRunnerFor("sweep: --ray")(spec, progress) : RunEnvelope(spec, progress);
  const std::vector<EnvelopeLimit> limits = EnvelopeLimits(spec, runs);
  WriteEnvelopeCsv(runs, limits, dir);
  WriteEnvelopeConfig(spec, dir);
  const std::string table = LimitsTable(spec, runs, limits);
  WriteLimitsTable(table, dir);

  const bool primary = spec.stepping.front();
  const double best = primary ? limits.front().stepping : limits.front().postural;
  if (one_heading) {
    // The Fig. 9 view: one row a force, at the first start time and duration.
    std::ofstream csv(dir + "/sweep.csv");
    csv << "force,heading_deg,duration,fell,recovered,steps,first_step_length,max_com_speed\n";
    for (const EnvelopeRun& r : runs) {
      if (r.stepping != primary || r.start_time != spec.start_times.front() ||
          r.duration != spec.durations.front())
        continue;
      csv << fmt::format("{},{},{},{:d},{:d},{},{:.4f},{:.4f}\n", r.force, r.heading_deg,
                         r.duration, r.fell, r.recovered, r.steps, r.first_step_length,
                         r.max_com_speed);
      if (!o.quiet)
        fmt::print("{:6.1f} N  {:9s}  {} step(s)  first {:.3f} m\n", r.force,
                   r.fell        ? "fell"
                   : r.recovered ? "recovered"
                                 : "standing",
                   r.steps, r.first_step_length);
    }
    csv.close();
    Gnuplot("sweep", dir);
  } else {
    Gnuplot("envelope", dir, EnvelopePlotVars(spec, limits));
  }
  if (!o.quiet) {
    if (one_heading)
      fmt::print("largest force recovered from {} N up without a failure: {}\n",
                 spec.forces.front(),
                 best < 0                     ? std::string("none")
                 : best >= spec.forces.back() ? fmt::format("≥ {} N (the largest swept)", best)
                                              : fmt::format("{} N", best));
    if (!one_heading) fmt::print("\n{}\n", table);
    fmt::print("{}\n", EnvelopeSummaryLine(runs, limits));
    fmt::print(
        "results in {}/runs.csv, {}/envelope.csv, {}/limits.md{}\n", dir, dir, dir,
        one_heading ? fmt::format(", {}/sweep.png", dir) : fmt::format(", {}/envelope.png", dir));
  }
  return best;
}

}  // namespace mstep

// The simulation harness: instability and time limits end a run, bad models are
// refused at load, a caller's own loop gives the harness's results, resets.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>

#include "mstep/simulation.h"
#include "test_util.h"

namespace mstep {
namespace {

namespace fs = std::filesystem;

using test::EditedRobot;
using test::ReadText;

TEST(Simulation, BadNumbersInTheModelAreRefusedAtLoadOnOneLine) {
  const struct {
    const char* name;
    const char* from;
    const char* to;
    const char* key;
  } cases[] = {
      {"negative_timestep", "timestep=\"0.001\"", "timestep=\"-1\"", "option timestep"},
      {"zero_timestep", "timestep=\"0.001\"", "timestep=\"0\"", "option timestep"},
      {"negative_armature", "<joint ", "<joint armature=\"-1\" ", "armature"},
  };
  for (const auto& c : cases) {
    const std::string robot = EditedRobot(c.name, [&](std::string xml) {
      const std::size_t at = xml.find(c.from);
      EXPECT_NE(at, std::string::npos) << c.name;
      return xml.replace(at, std::strlen(c.from), c.to);
    });
    try {
      LoadRobot(robot);
      ADD_FAILURE() << c.name << ": loaded";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("robot.xml"), std::string::npos) << what;
      EXPECT_NE(what.find(c.key), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    } catch (const std::exception& e) {
      // MuJoCo's compiler may refuse it first: also an Error, never another exception.
      ADD_FAILURE() << c.name << ": " << e.what();
    }
  }
}

TEST(Simulation, ARobotAuthoredInOtherAxesIsPushedAsTheSameRobot) {
  // humanoid56 authored as dm_control's CMU humanoid is: its pelvis frame y
  // up and z forward (90° about x), the robot facing -y in its keyframe. It
  // is turned to face +x, and a push forward is a push to its front.
  const Eigen::Quaterniond pelvis(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond content = pelvis.conjugate() * Eigen::Quaterniond(Eigen::AngleAxisd(
                                                              -M_PI / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond facing_y =
      Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ())) *
      content.conjugate();
  auto quat = [](const Eigen::Quaterniond& q) {
    return fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}", q.w(), q.x(), q.y(), q.z());
  };
  const std::string robot = EditedRobot("other_axes", [&](std::string xml) {
    auto replace = [&](const std::string& from, const std::string& to) {
      const std::size_t at = xml.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      if (at != std::string::npos) xml.replace(at, from.size(), to);
    };
    replace("<body name=\"pelvis\" pos=\"0 0 0.9\">",
            "<body name=\"pelvis\" pos=\"0 0 0.9\" quat=\"" + quat(pelvis) + "\">");
    replace("<freejoint name=\"root\"/>",
            "<freejoint name=\"root\"/><frame quat=\"" + quat(content) + "\">");
    replace("    </body>\n  </worldbody>", "    </frame></body>\n  </worldbody>");
    replace("0 0 0.85443149 1 0 0 0", "0 0 0.85443149 " + quat(facing_y));
    return xml;
  });
  const RobotModel turned = LoadRobot(robot);
  EXPECT_NEAR(turned.turned, M_PI / 2, 1e-9);
  // Within postural balance (40 N for 0.5 s, no step), the same motion.
  {
    Scenario a = test::PushScenario(40, 0.5, 0, true, 3.0), b = a;
    a.robot = robot;
    Simulation sa(a), sb(b);
    double apart = 0.0;
    while (sa.d()->time < a.sim_time - 1e-9) {
      sa.Step();
      sb.Step();
      apart = std::max(apart, (sa.state().com - sb.state().com).norm());
    }
    EXPECT_LT(apart, 1e-6);
    EXPECT_TRUE(sa.Summary().recovered);
    EXPECT_TRUE(sa.Summary().steps.empty());
  }
  // Beyond it (150 N), steps forward. (Its steps are not compared with
  // humanoid56's: the rounding of the frames' quaternions alone moves them.)
  Scenario a = test::PushScenario(150, 0.5, 0, true, 5.0);
  a.robot = robot;
  const RunSummary r = Simulation(a).Run();
  EXPECT_TRUE(r.recovered);
  ASSERT_FALSE(r.steps.empty());
  const StepRecord& first = r.steps.front();
  EXPECT_GT(first.land_pos.x() - first.lift_pos.x(), 0.2);
  EXPECT_LT(std::abs(first.land_pos.y() - first.lift_pos.y()), 0.1);
}

using test::RobotWithToes;

TEST(Simulation, ToesAreHeldAsTheRigidSoleThePlanTakes) {
  // The toes are the feet's: neither the legs' nor the upper body's. Held by
  // their servo, a robot with toes moves as its twin whose toes are welded
  // on; without it (toe_give so large that it does nothing) a toe folds
  // under the foot's load and the same push fells the robot.
  const std::string jointed = RobotWithToes("toes", true);
  const std::string welded = RobotWithToes("welded_toes", false);
  const RobotModel toes = LoadRobot(jointed);
  const mjModel* m = toes.m();
  int toe_qpos[2];
  for (int side = 0; side < 2; ++side) {
    const int toe =
        mj_name2id(m, mjOBJ_JOINT, (std::string("toe_") + SideName(Side(side))).c_str());
    ASSERT_GE(toe, 0);
    toe_qpos[side] = m->jnt_qposadr[toe];
    const FootModel& f = toes.feet[side];
    EXPECT_EQ(f.toe_dofs, std::vector<int>{m->jnt_dofadr[toe]});
    EXPECT_EQ(std::count(toes.upper_body_dofs.begin(), toes.upper_body_dofs.end(), f.toe_dofs[0]),
              0);
    EXPECT_EQ(std::count(f.leg_dofs.begin(), f.leg_dofs.end(), f.toe_dofs[0]), 0);
    // Its inertia is its armature and its body's; its lever the 3 cm of
    // sole in front of the hinge.
    EXPECT_GT(f.toe_inertia[0], 0.01);
    EXPECT_LT(f.toe_inertia[0], 0.0103);
    EXPECT_NEAR(f.toe_lever[0], 0.03, 1e-9);
  }
  const ToeServo servo =
      ToeServoGains(toes, toes.feet[0], 0, LoadControllerConfig(test::ConfigPath()).tasks);
  EXPECT_NEAR(servo.stiffness, toes.mass * 9.81 * 0.03 / 0.02, 1.0);

  auto run = [&](const std::string& robot, const char* give, double* toe_bend,
                 std::vector<Eigen::Vector3d>* com) {
    Scenario push = test::PushScenario(60, 0.5, 0, false, 4.0);
    push.robot = robot;
    if (give) push.gains = {{"tasks.toe_give", give}};
    Simulation sim(push);
    while (sim.d()->time < push.sim_time - 1e-9 && !sim.RunOver()) {
      sim.Step();
      if (toe_bend)
        for (int adr : toe_qpos) *toe_bend = std::max(*toe_bend, std::abs(sim.d()->qpos[adr]));
      if (com) com->push_back(sim.state().com);
    }
    return sim.Summary();
  };
  double bend = 0;
  std::vector<Eigen::Vector3d> com_toes, com_welded;
  EXPECT_TRUE(run(jointed, nullptr, &bend, &com_toes).recovered);
  EXPECT_TRUE(run(welded, nullptr, nullptr, &com_welded).recovered);
  EXPECT_LT(bend, 0.05);
  ASSERT_EQ(com_toes.size(), com_welded.size());
  double apart = 0;
  for (std::size_t i = 0; i < com_toes.size(); ++i)
    apart = std::max(apart, (com_toes[i] - com_welded[i]).norm());
  EXPECT_LT(apart, 0.005);
  double loose_bend = 0;
  EXPECT_FALSE(run(jointed, "1000", &loose_bend, nullptr).recovered);
  EXPECT_GT(loose_bend, 0.2);
}

TEST(Simulation, MujocoLoadErrorsAreOneLine) {
  const std::string robot =
      EditedRobot("broken_xml", [](std::string xml) { return xml.replace(xml.find("<geom"), 5, "<goem"); });
  try {
    LoadRobot(robot);
    FAIL() << "loaded";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("robot.xml"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Simulation, AnUnstableSimulationEndsTheRunAsFallen) {
  // A 50 ms step (50 times the robot's) is unstable under a strong push;
  // MuJoCo then resets the data, and without a check the run would start over
  // for ever.
  const std::string robot = EditedRobot("coarse", [](std::string xml) {
    return xml.replace(xml.find("timestep=\"0.001\""), 16, "timestep=\"0.05\"");
  });
  Scenario s = test::PushScenario(300, 0.5, 0, true, 30.0);
  s.robot = robot;
  s.pushes[0].time = 0.5;
  Simulation sim(s);
  const RunSummary r = sim.Run();
  EXPECT_TRUE(r.fell);
  EXPECT_GT(r.mujoco_warnings, 0);
  EXPECT_LT(r.sim_time, 5.0);  // not 30 s of starting over
  EXPECT_FALSE(r.recovered);
  EXPECT_TRUE(r.unstable);
  EXPECT_FALSE(r.upright);  // MuJoCo's reset put the robot back standing
  // The fall is when MuJoCo found the bad number, not the reset's time zero.
  EXPECT_GT(r.fall_time, 0.5);
  EXPECT_LE(r.fall_time, r.sim_time);
}

TEST(Simulation, NonFiniteStateIsCaughtAndTheRunEnds) {
  Simulation sim(test::PushScenario(0, 0, 0, true, 3.0));
  for (int i = 0; i < 200; ++i) sim.Step();
  sim.d()->qvel[7] = std::nan("");
  for (int i = 0; i < 5; ++i) sim.Step();
  const RunSummary r = sim.Summary();
  EXPECT_TRUE(r.fell);
  EXPECT_EQ(r.fall_reason, "simulation unstable");
  EXPECT_NEAR(r.fall_time, 0.2, 0.0015);  // when the NaN was found
  EXPECT_TRUE(sim.unstable());
  EXPECT_TRUE(r.unstable);
  EXPECT_FALSE(r.upright);
  for (int a = 0; a < sim.m()->nu; ++a) EXPECT_TRUE(std::isfinite(sim.d()->ctrl[a])) << a;
}

TEST(Simulation, UprightIsTheLeanTheRobotStandsWith) {
  // humanoid56 standing with its chest pitched 0.15 rad forward (as PAL
  // TALOS's own `walk_pose` stands), quiet: recovered, its trunk as it began.
  const std::string robot = EditedRobot("leant", [](std::string xml) {
    const std::string upright = "1 0 0 0  1 0 0 0  1 0 0 0";
    xml.replace(xml.find(upright), upright.size(), "1 0 0 0  0.99718882 0 0.07492971 0  1 0 0 0");
    return xml;
  });
  Scenario s = test::PushScenario(0, 0, 0, true, 3.0);
  s.robot = robot;
  Simulation sim(s);
  const RunSummary r = sim.Run();
  EXPECT_FALSE(r.fell);
  EXPECT_GT(sim.TrunkTilt().x(), 0.12);  // leant forward past kUprightTilt
  EXPECT_LT(r.max_trunk_pitch, 0.2);
  EXPECT_TRUE(r.upright);
  EXPECT_TRUE(r.recovered);
}

TEST(Simulation, AWallClockLimitStopsARun) {
  Scenario s = test::PushScenario(0, 0, 0, true, 1000.0);
  s.options.max_wall_time = 0.2;
  Simulation sim(s);
  const RunSummary r = sim.Run();
  EXPECT_TRUE(r.timed_out);
  EXPECT_FALSE(r.fell);
  EXPECT_GT(r.sim_time, 0.0);
  EXPECT_LT(r.sim_time, 1000.0);
}

TEST(Simulation, ResetForgetsPushesAddedForTheRunBefore) {
  Simulation sim(test::PushScenario(0, 0, 0, true, 2.0));
  for (int i = 0; i < 100; ++i) sim.Step();
  sim.AddPush(Push{0.5, 0.2, 150, 0, "", Eigen::Vector3d::Zero()});
  sim.Reset();
  double most = 0;
  while (sim.d()->time < 1.0) {
    sim.Step();
    most = std::max(most, sim.push_force().norm());
  }
  EXPECT_EQ(most, 0.0);
  EXPECT_EQ(sim.controller().steps().size(), 0u);
}

TEST(Simulation, StateIsTheStandingRobotBeforeTheFirstStep) {
  Simulation sim(test::PushScenario(0, 0, 0, true, 1.0));
  EXPECT_NEAR(sim.state().com.z(), sim.robot().standing_com_height, 1e-9);
  EXPECT_NEAR(sim.state().com_vel.norm(), 0.0, 1e-9);
}

// A caller that owns the model and data and calls mj_step itself gets the
// harness's results bit for bit (the Python Controller is this loop).
TEST(Simulation, ACallersOwnLoopGivesTheSameRunBitForBit) {
  const Scenario s = test::PushScenario(100, 0.5, 10, true, 2.5);
  Simulation own(s);
  own.RecordLog(3000);
  const RunSummary a = own.Run();

  const RobotModel robot = LoadRobot(s.robot);
  MjModelPtr m(mj_copyModel(nullptr, robot.m()));
  MjDataPtr d(mj_makeData(m.get()));
  Simulation caller(s, own.config(), m.get(), d.get());
  caller.RecordLog(3000);
  caller.Reset();
  while (d->time < s.sim_time - 1e-9) {
    caller.Control();
    mj_step(m.get(), d.get());
  }
  caller.FinishControl();
  const RunSummary b = caller.Summary();
  ASSERT_GE(a.steps.size(), 1u);
  test::ExpectSameRun(a, b);
  const std::vector<double> own_rows = own.LogRows(), caller_rows = caller.LogRows();
  ASSERT_EQ(own_rows.size(), caller_rows.size());
  for (std::size_t i = 0; i < own_rows.size(); ++i) {
    const double x = own_rows[i], y = caller_rows[i];
    ASSERT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << "log value " << i;
  }
}

// A scenario's gains run exactly as the same values in a gains file do, and
// they are set over the robot's own gains.
TEST(Simulation, AScenariosGainsRunAsAGainsFileWithThemAndOverTheRobotsOwn) {
  Scenario with_gains = test::PushScenario(100, 0.5, 30, true, 3.0);
  with_gains.gains = {{"stepping.alpha", "0.4"}};
  ControllerConfig file_config = LoadControllerConfig(with_gains.controller);
  file_config.stepping.alpha = 0.4;
  Scenario from_file = test::PushScenario(100, 0.5, 30, true, 3.0);
  from_file.controller = test::TempDir() + "/alpha_0.4.yaml";
  std::ofstream(from_file.controller) << ToYaml(file_config);
  Simulation a(with_gains), b(from_file), shipped(test::PushScenario(100, 0.5, 30, true, 3.0));
  EXPECT_EQ(a.config().stepping.alpha, 0.4);
  const RunSummary ra = a.Run(), rb = b.Run(), rs = shipped.Run();
  ASSERT_GE(ra.steps.size(), 1u);
  test::ExpectSameRun(ra, rb);
  EXPECT_NE(ra.steps[0].lift_time, rs.steps[0].lift_time);  // the gain acted: a smaller shift

  // The H1's description sets its own landing_depth; the scenario's wins.
  Scenario h1 = test::BaseScenario(1.0);
  h1.robot = MSTEP_SOURCE_DIR "/models/unitree_h1.yaml";
  ASSERT_FALSE(MenagerieDir().empty()) << "MuJoCo Menagerie's models are not installed";
  EXPECT_EQ(Simulation(h1).config().stepping.landing_depth, 0.094);
  h1.gains = {{"stepping.landing_depth", "0"}};
  EXPECT_EQ(Simulation(h1).config().stepping.landing_depth, 0.0);
}

// Without its controller driving, the harness leaves d->ctrl to the caller
// and judges the run as ever: a robot given no torque falls, with the push
// applied, no step taken and the controller's log columns empty.
TEST(Simulation, WithoutItsControllerTheHarnessJudgesTheCallersTorques) {
  Scenario s = test::PushScenario(50, 0.2, 0, true, 3.0);
  s.pushes[0].time = 0.1;  // before the unpowered robot is down
  Simulation sim(s);
  sim.SetDrive(false);
  sim.RecordLog(3000);
  const RunSummary r = sim.Run();
  EXPECT_TRUE(r.fell);
  EXPECT_FALSE(r.recovered);
  EXPECT_TRUE(r.steps.empty());
  const std::vector<std::string> names = LogColumnNames();
  const std::size_t columns = names.size();
  auto column = [&](const std::string& name) {
    return std::find(names.begin(), names.end(), name) - names.begin();
  };
  double max_push = 0;
  const std::vector<double> rows = sim.LogRows();
  for (std::size_t row = 0; row < rows.size() / columns; ++row) {
    const double* v = rows.data() + row * columns;
    for (const char* name : {"p_trigger_x", "plan_left_fz", "ldot_d_x", "kdot_a_z", "s_des_x"})
      ASSERT_TRUE(std::isnan(v[column(name)])) << name << " at row " << row;
    ASSERT_TRUE(std::isfinite(v[column("com_x")]));
    for (int a = 0; a < sim.m()->nu; ++a) ASSERT_EQ(sim.d()->ctrl[a], 0.0);
    max_push = std::max(max_push, v[column("push_x")]);
  }
  EXPECT_DOUBLE_EQ(max_push, 50.0);

  // Driving (the default), the same push is recovered standing.
  Simulation driven(s);
  EXPECT_TRUE(driven.drive());
  EXPECT_TRUE(driven.Run().recovered);
}

TEST(Simulation, LogRowsHaveOneValuePerColumn) {
  Simulation sim(test::PushScenario(0, 0, 0, true, 0.05));
  sim.RecordLog(100);
  sim.Run();
  const std::size_t columns = LogColumnNames().size();
  const std::vector<double> rows = sim.LogRows();
  EXPECT_EQ(rows.size(), 50 * columns);
  EXPECT_DOUBLE_EQ(rows[0], 0.0);  // time of the first tick
  EXPECT_DOUBLE_EQ(rows[columns], 0.001);
}

// A log that keeps only its last rows holds them in time order, the same
// values as the whole log's last rows.
TEST(Simulation, ALogOfItsLastRowsKeepsTheLatestInOrder) {
  const Scenario s = test::PushScenario(60, 0.02, 0, true, 0.08);
  Simulation all(s), last(s);
  all.RecordLog(100);
  last.RecordLog(100, 30);
  all.Run();
  last.Run();
  const std::size_t columns = LogColumnNames().size();
  const std::vector<double> every = all.LogRows(), kept = last.LogRows();
  ASSERT_EQ(every.size(), 80 * columns);
  ASSERT_EQ(kept.size(), 30 * columns);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const double x = every[every.size() - kept.size() + i], y = kept[i];
    ASSERT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << "value " << i;
  }
  EXPECT_NEAR(kept[0], 0.05, 1e-9);  // the time of the first row kept
}

}  // namespace
}  // namespace mstep

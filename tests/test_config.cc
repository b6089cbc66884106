// Loading configuration and scenarios: the defaults are the paper's, every
// bad input is a one-line error naming the file and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <utility>
#include <vector>

#include "mstep/config.h"
#include "mstep/robot.h"
#include "test_util.h"

namespace mstep {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = mstep::test::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

void ExpectError(const std::function<void()>& load, const std::string& file,
                 const std::string& needle) {
  try {
    load();
    ADD_FAILURE() << "no error; expected: " << needle;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

TEST(ControllerConfig, ShippedFileHoldsThePapersValues) {
  const ControllerConfig c = LoadControllerConfig(test::ConfigPath());
  EXPECT_EQ(c.stepping.trigger.d_l, 4);
  EXPECT_EQ(c.stepping.trigger.d_k, 4);
  EXPECT_EQ(c.stepping.lift.d_l, 2);
  EXPECT_EQ(c.stepping.lift.d_k, 2);
  EXPECT_EQ(c.stepping.target.d_l, 4);
  EXPECT_EQ(c.stepping.target.d_k, 25);
  EXPECT_EQ(c.stepping.lift_polygon_scale, 0.7);
  EXPECT_EQ(c.stepping.lift_length_scale, 0.8);
  EXPECT_EQ(c.stepping.landing_distance, 0.02);
  EXPECT_EQ(c.stepping_priority, Priority::kAngular);
  EXPECT_EQ(c.stepping.target_indicator, StepIndicator::kDesiredCop);
  EXPECT_EQ(c.stepping.swing_timing, SwingTiming::kReactive);
  // The struct defaults and the file agree: an empty file gives the same.
  const ControllerConfig d = LoadControllerConfig(Write("empty.yaml", "{}\n"));
  EXPECT_EQ(ToYaml(c), ToYaml(d));
}

TEST(ControllerConfig, SavedYamlLoadsBackTheSame) {
  ControllerConfig c;
  c.momentum.gamma_lp = Eigen::Vector3d(1, 2, 3);
  c.stepping.alpha = 0.123;
  c.balance_priority = Priority::kAngular;
  c.stepping.target_indicator = StepIndicator::kCapturePoint;
  c.stepping.swing_timing = SwingTiming::kTimed;
  c.stepping.step_time = 0.35;
  const std::string path = Write("roundtrip.yaml", ToYaml(c));
  EXPECT_EQ(ToYaml(LoadControllerConfig(path)), ToYaml(c));
}

TEST(ControllerConfig, TimesScaleWithTheRobotsPendulum) {
  ControllerConfig c;
  c.tasks.joint_limit_time = 0.02;
  c.tasks.friction_velocity = 0.05;
  const double z_ref = c.reference_com_height;
  // A robot whose CoM stands a quarter as high falls twice as fast.
  EXPECT_EQ(TimeScale(c, 0.25 * z_ref), 0.5);
  const ControllerConfig q = ScaleTimes(c, 0.25 * z_ref);
  // Each (scaled, given) pair: times halve; rates double and stiffnesses
  // quadruple, so that a PD loop keeps its damping ratio.
  const auto& s = q.stepping;
  const auto& k = q.tasks;
  const auto& m = q.momentum;
  const std::vector<std::pair<double, double>> times = {
      {s.max_lift_time, c.stepping.max_lift_time},
      {s.max_landing_time, c.stepping.max_landing_time},
      {s.settle_time, c.stepping.settle_time},
      {s.recovery_time, c.stepping.recovery_time},
      {s.loose_foot_time, c.stepping.loose_foot_time},
      {s.step_time, c.stepping.step_time},
      {k.joint_limit_time, c.tasks.joint_limit_time}};
  const std::vector<std::pair<double, double>> rates = {
      {m.gamma_ld.x(), c.momentum.gamma_ld.x()}, {m.gamma_kd.z(), c.momentum.gamma_kd.z()},
      {m.upright_rate, c.momentum.upright_rate}, {k.swing_kd, c.tasks.swing_kd},
      {k.contact_kd, c.tasks.contact_kd},        {s.trigger.d_l, c.stepping.trigger.d_l},
      {s.target.d_k, c.stepping.target.d_k}};
  const std::vector<std::pair<double, double>> stiffnesses = {
      {m.gamma_lp.y(), c.momentum.gamma_lp.y()},
      {k.swing_kp, c.tasks.swing_kp},
      {k.posture_kp, c.tasks.posture_kp},
      {s.crossover_swing_kp, c.stepping.crossover_swing_kp}};
  for (const auto& [scaled, given] : times) EXPECT_DOUBLE_EQ(scaled, 0.5 * given);
  for (const auto& [scaled, given] : rates) EXPECT_DOUBLE_EQ(scaled, 2 * given);
  for (const auto& [scaled, given] : stiffnesses) EXPECT_DOUBLE_EQ(scaled, 4 * given);
  // Kept: accelerations, weights, lengths (scaled elsewhere), friction.
  EXPECT_EQ(q.tasks.swing_max_acc, c.tasks.swing_max_acc);
  EXPECT_EQ(q.tasks.swing_foot_weight, c.tasks.swing_foot_weight);
  EXPECT_EQ(q.stepping.alpha, c.stepping.alpha);
  EXPECT_EQ(q.tasks.friction_velocity, c.tasks.friction_velocity);
  // Within 0.05 % of the reference the scale rounds to 1 and nothing
  // changes, bit for bit; with the reference 0 nothing is scaled.
  EXPECT_EQ(TimeScale(c, 1.0004 * z_ref), 1.0);
  EXPECT_EQ(ToYaml(ScaleTimes(c, 1.0004 * z_ref)), ToYaml(c));
  EXPECT_EQ(TimeScale(c, 1.01 * z_ref), 1.005);
  c.reference_com_height = 0;
  EXPECT_EQ(ToYaml(ScaleTimes(c, 0.25 * z_ref)), ToYaml(c));
  EXPECT_THROW(TimeScale(ControllerConfig{}, 0.0), Error);
}

TEST(ControllerConfig, BadInputIsAnError) {
  const std::string f = "bad_controller.yaml";
  auto load = [&](const std::string& text) {
    const std::string p = Write(f, text);
    return [p] { LoadControllerConfig(p); };
  };
  ExpectError(load("momentum: {gamma_lp: [1, 2]}\n"), f, "momentum.gamma_lp: expected a list of 3");
  ExpectError(load("momentum: {gamma_xx: 1}\n"), f, "momentum.gamma_xx: unknown key");
  // An unknown key's error names the known key meant: the same name in
  // another section, or this section's key a letter or two away; nothing
  // when no key is near.
  ExpectError(load("stepping: {swing_max_acc: 50}\n"), f,
              "stepping.swing_max_acc: unknown key; did you mean tasks.swing_max_acc?");
  ExpectError(load("stepping: {landing_dept: 0.1}\n"), f,
              "stepping.landing_dept: unknown key; did you mean stepping.landing_depth?");
  ExpectError(load("tasks: {swing_foot_wieght: 400}\n"), f,
              "tasks.swing_foot_wieght: unknown key; did you mean tasks.swing_foot_weight?");
  // Two letters swapped are one slip, not two.
  ExpectError(load("stepping: {aplha: 0.5}\n"), f,
              "stepping.aplha: unknown key; did you mean stepping.alpha?");
  EXPECT_EQ(EditDistance("mjfc", "mjcf"), 1u);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(NearestWord("heading", {"force", "heading_deg", "time"}), "heading_deg");
  EXPECT_EQ(NearestWord("zmp_margin", {"alpha", "l0"}), "");
  const std::string far = Write(f, "stepping: {zmp_margin: 1}\n");
  try {
    LoadControllerConfig(far);
    ADD_FAILURE() << "no error for stepping.zmp_margin";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), far + ": stepping.zmp_margin: unknown key");
  }
  ExpectError(load("contact: {friction: -1}\n"), f, "contact.friction: expected a number > 0");
  ExpectError(load("contact: {friction: .nan}\n"), f, "expected a finite number");
  ExpectError(load("contact: {friction: fast}\n"), f, "expected a number, got 'fast'");
  ExpectError(load("balance_priority: sideways\n"), f,
              "balance_priority: expected linear or angular");
  ExpectError(load("stepping: {lift_polygon_scale: 1.5}\n"), f, "in [0, 1]");
  ExpectError(load("stepping: {target_indicator: zmp}\n"), f,
              "stepping.target_indicator: expected desired_cop or capture_point, got 'zmp'");
  ExpectError(load("stepping: {swing_timing: planned}\n"), f,
              "stepping.swing_timing: expected reactive or timed, got 'planned'");
  ExpectError(load("stepping: {step_time: 0}\n"), f, "stepping.step_time: expected a number > 0");
  ExpectError(load("reference_com_height: -0.9\n"), f,
              "reference_com_height: expected a number >= 0");
  ExpectError(load("stepping: [1, 2]\n"), f, "stepping: expected a mapping");
  ExpectError(load("momentum: {gamma_lp: [1, 2, 3]\n"), f, "not valid YAML");
  ExpectError(load("tasks: {momentum_constraint: false, torque_limits: true}\n"), f,
              "tasks.momentum_constraint: false takes neither tasks.torque_limits");
  ExpectError(load("tasks: {momentum_constraint: false, joint_limit_time: 0.02}\n"), f,
              "nor tasks.joint_limit_time");
  ExpectError([] { LoadControllerConfig("/nonexistent/gains.yaml"); }, "/nonexistent/gains.yaml",
              "cannot open file");
}

TEST(Scenario, LoadsPushesBoxesAndOptions) {
  const std::string p =
      Write("scenario.yaml",
            "sim_time: 3\n"
            "pushes:\n  - {time: 1, duration: 0.5, force: 120, heading_deg: 45, "
            "body: pelvis, point: [0, 0, 0.1]}\n"
            "boxes:\n  - {time: 2, mass: 4, size: [0.3, 0.3, 0.3], speed: 6, "
            "heading_deg: 180, height: 1.1}\n"
            "options: {stepping: false, collision_avoidance: false, priority: angular}\n");
  const Scenario s = LoadScenario(p);
  EXPECT_EQ(s.sim_time, 3);
  ASSERT_EQ(s.pushes.size(), 1u);
  EXPECT_EQ(s.pushes[0].force, 120);
  EXPECT_EQ(s.pushes[0].heading_deg, 45);
  EXPECT_EQ(s.pushes[0].body, "pelvis");
  EXPECT_EQ(s.pushes[0].point.z(), 0.1);
  ASSERT_EQ(s.boxes.size(), 1u);
  EXPECT_EQ(s.boxes[0].mass, 4);
  EXPECT_FALSE(s.options.stepping);
  EXPECT_FALSE(s.options.collision_avoidance);
  EXPECT_EQ(s.options.priority, "angular");
  EXPECT_EQ(s.robot, DefaultRobotPath());
}

// A scenario's `gains:` sets keys of the gains file for its run, and is saved
// with it, so a run's scenario.yaml runs the same gains again.
TEST(Scenario, GainsAreTheGainsFilesKeysAndAreSavedWithTheScenario) {
  const Scenario s = LoadScenario(
      Write("gains.yaml", "gains: {stepping.leg_use: 0.9, tasks.torque_limits: true}\n"));
  ASSERT_EQ(s.gains.size(), 2u);
  EXPECT_EQ(s.gains[0].first, "stepping.leg_use");
  EXPECT_EQ(s.gains[0].second, "0.9");
  EXPECT_EQ(s.gains[1].first, "tasks.torque_limits");
  const Scenario again = LoadScenario(Write("gains_again.yaml", ToYaml(s)));
  EXPECT_EQ(again.gains, s.gains);
  EXPECT_TRUE(LoadScenario(Write("no_gains.yaml", "sim_time: 2\n")).gains.empty());
}

TEST(Scenario, BadInputIsAnError) {
  const std::string f = "bad_scenario.yaml";
  auto load = [&](const std::string& text) {
    const std::string p = Write(f, text);
    return [p] { LoadScenario(p); };
  };
  ExpectError(load("pushes:\n  - {time: 1, duration: -0.5, force: 10}\n"), f,
              "pushes[0].duration: expected a number >= 0");
  ExpectError(load("pushes:\n  - {time: 1, duration: 0.5, force: 10, colour: red}\n"), f,
              "pushes[0].colour: unknown key");
  ExpectError(load("pushes: 3\n"), f, "pushes: expected a list");
  ExpectError(load("sim_time: -1\n"), f, "sim_time: expected a number > 0");
  ExpectError(load("sim_time: ten\n"), f, "sim_time: expected a number");
  ExpectError(load("pushes:\n  - {force: .inf}\n"), f, "pushes[0].force: expected a finite number");
  ExpectError(load("boxes:\n  - {mass: 0}\n"), f, "boxes[0].mass: expected a number > 0");
  ExpectError(load("options: {stepping: maybe}\n"), f, "options.stepping: expected true or false");
  ExpectError(load("options: {priority: up}\n"), f, "options.priority: expected linear or angular");
  ExpectError(load("robot: nowhere.yaml\n"), f, "robot: file not found");
  ExpectError(load("wind: 3\n"), f, "wind: unknown key");
  ExpectError(load("gains: 3\n"), f, "gains: expected a mapping of gains");
  ExpectError(load("gains: {[1]: 2}\n"), f, "gains: expected dotted keys of the gains file");
  ExpectError(load("gains: {stepping.nope: 1}\n"), f, "gains: stepping.nope: unknown key");
  ExpectError(load("gains: {stepping.alpha: far}\n"), f,
              "gains: stepping.alpha: expected a number, got 'far'");
}

// A file named where a file belongs: missing, a folder, or a path too long
// for the system are each one line naming what was asked for, never an
// exception of the file system's.
TEST(Config, CheckFileNamesWhatWasAskedForAndWhy) {
  auto message = [](const std::string& path) {
    try {
      CheckFile(path, "sweep: --robot");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("/no/robot.yaml"), "sweep: --robot: file not found: /no/robot.yaml");
  EXPECT_EQ(message(MSTEP_SOURCE_DIR "/models"),
            "sweep: --robot: expected a file, got a folder: " MSTEP_SOURCE_DIR "/models");
  const std::string long_path = "/" + std::string(5000, 'a') + ".yaml";
  EXPECT_EQ(message(long_path), "sweep: --robot: file not found: " + long_path);
  EXPECT_EQ(message("/dev/null"),
            "sweep: --robot: expected a file, got a device or pipe: /dev/null");
  EXPECT_EQ(message(MSTEP_SOURCE_DIR "/models/humanoid56.yaml"), "no error");
  Scenario s;
  s.robot = MSTEP_SOURCE_DIR "/models";
  s.controller = DefaultControllerPath();
  EXPECT_THROW(
      {
        try {
          CheckScenarioValues(s, "my scenario");
        } catch (const Error& e) {
          EXPECT_STREQ(e.what(),
                       "my scenario: robot: expected a file, got a folder: " MSTEP_SOURCE_DIR
                       "/models");
          throw;
        }
      },
      Error);
}

// A key given twice is refused, at any depth and in every kind of file: the
// parser keeps both, and a lookup would take the first without a word.
TEST(Config, AKeyGivenTwiceIsAnErrorNamingItsLine) {
  const std::string gains = Write("twice.yaml", "stepping:\n  alpha: 0.5\n  alpha: 0.6\n");
  ExpectError([&] { LoadControllerConfig(gains); }, "twice.yaml",
              "line 3: stepping.alpha: given twice");
  const std::string scenario =
      Write("twice_scenario.yaml", "sim_time: 2\npushes:\n  - {force: 1, force: 2}\n");
  ExpectError([&] { LoadScenario(scenario); }, "twice_scenario.yaml",
              "pushes[0].force: given twice");
  // A robot's own gains appended a second time (`cat gains.yaml >> robot.yaml`).
  std::string robot = test::ReadText(test::RobotPath());
  const std::string mjcf = "mjcf: humanoid56.xml";
  ASSERT_NE(robot.find(mjcf), std::string::npos);
  robot.replace(robot.find(mjcf), mjcf.size(), "mjcf: " MSTEP_SOURCE_DIR "/models/humanoid56.xml");
  const std::string twice = Write("twice_robot.yaml", robot +
                                                          "controller:\n  stepping.alpha: 0.5\n"
                                                          "controller:\n  stepping.alpha: 0.6\n");
  ExpectError([&] { LoadRobot(twice); }, "twice_robot.yaml", "controller: given twice");
}

// A relative path that is not there, but names a file mstep ships, says
// where that one lies; elsewhere the error is the plain one.
TEST(Config, AMissingRelativePathThatNamesAShippedFileSaysWhereThatLies) {
  const std::string shipped = DataDir() + "/scenarios/boxes.yaml";
  ASSERT_TRUE(std::filesystem::is_regular_file(shipped));
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(test::TempDir());
  ExpectError([] { LoadScenario("scenarios/boxes.yaml"); }, "scenarios/boxes.yaml",
              "cannot open file (relative to the current folder; mstep's own "
              "scenarios/boxes.yaml is ");
  ExpectError([] { LoadScenario("scenarios/nothing.yaml"); }, "scenarios/nothing.yaml",
              "cannot open file");
  EXPECT_EQ(CannotOpen("scenarios/nothing.yaml"), "cannot open file");
  EXPECT_EQ(CannotOpen("/abs/scenarios/boxes.yaml"), "cannot open file");
  std::filesystem::current_path(cwd);
}

// Every shipped scenario loads, and the capture-point one runs the timed swing.
TEST(Config, ShippedScenariosLoad) {
  namespace fs = std::filesystem;
  int loaded = 0;
  for (const auto& entry : fs::directory_iterator(MSTEP_SOURCE_DIR "/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(LoadScenario(entry.path().string())) << entry.path();
    ++loaded;
  }
  EXPECT_GE(loaded, 10);
  const Scenario cp = LoadScenario(MSTEP_SOURCE_DIR "/scenarios/capture_point_150.yaml");
  const ControllerConfig c = WithOverrides(LoadControllerConfig(cp.controller), cp.gains, "cp");
  EXPECT_EQ(c.stepping.swing_timing, SwingTiming::kTimed);
  EXPECT_EQ(c.stepping.target_indicator, StepIndicator::kCapturePoint);
}

// Inputs the fuzzers found (fuzz/regressions/KIND-NAME): each is refused with
// an Error whose message is one line, or loads.
TEST(Config, FuzzFindingsAreRefusedOnOneLine) {
  namespace fs = std::filesystem;
  const std::string dir = test::TempDir() + "/regressions";
  fs::create_directories(dir);
  fs::copy_file(MSTEP_SOURCE_DIR "/models/humanoid56.xml", dir + "/humanoid56.xml",
                fs::copy_options::overwrite_existing);
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(MSTEP_SOURCE_DIR "/fuzz/regressions")) {
    const std::string name = entry.path().filename().string();
    const std::string kind = name.substr(0, name.find('-'));
    const std::string input = dir + "/input.yaml";
    fs::copy_file(entry.path(), input, fs::copy_options::overwrite_existing);
    try {
      if (kind == "scenario") LoadScenario(input);
      else if (kind == "config") LoadControllerConfig(input);
      else if (kind == "robot") LoadRobot(input);
      else ADD_FAILURE() << name << ": unknown kind";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << name << ": " << e.what();
    }
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

TEST(Config, ErrorMessagesEscapeControlCharacters) {
  const Error e("a.yaml: key 'x\ny\x01': unknown key");
  EXPECT_STREQ(e.what(), "a.yaml: key 'x\\ny\\x01': unknown key");
}

}  // namespace
}  // namespace mstep

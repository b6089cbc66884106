// The command line: outputs written where asked, bad input exits with 2 and
// one line on stderr.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_util.h"
#include "test_util.h"

namespace {

using mstep::test::RunCli;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Temp(const std::string& name) { return mstep::test::TempDir() + "/" + name; }

TEST(Cli, PushWritesSummaryAndLog) {
  const std::string out = Temp("cli_push");
  const mstep::test::CliResult r = RunCli(
      "push --force 30 --duration 0.2 --heading 0 --time 0.2 --sim-time 1 "
      "--no-stepping --out " +
      out);
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string summary = Read(out + "/summary.json");
  for (const char* key :
       {"\"fell\": false", "\"fall_time\": null", "\"recovered\"", "\"steps\"",
        "\"foot_collisions\"", "\"max_com_speed\"", "\"initial_com\"", "\"final_com\"",
        "\"solver_failures\": 0", "\"sim_time\"", "\"wall_time\""})
    EXPECT_NE(summary.find(key), std::string::npos) << key << " in\n" << summary;
  const std::string log = Read(out + "/log.csv");
  EXPECT_EQ(log.rfind("time,com_x", 0), 0u);
  int rows = 0;
  for (char c : log) rows += c == '\n';
  EXPECT_EQ(rows, 1 + 1000);  // header and one row a 1 ms tick
  EXPECT_NE(Read(out + "/controller.yaml").find("gamma_lp"), std::string::npos);
}

TEST(Cli, AStepInTheAirWhenTheRunEndsIsSaidSo) {
  // 150 N forward lifts the left foot at about 0.43 s; the run ends at 0.75 s.
  const mstep::test::CliResult r =
      RunCli("push --force 150 --duration 0.5 --heading 0 --time 0.3 --sim-time 0.75 --out " +
             Temp("cli_in_the_air"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("still in the air at the end"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("land -1"), std::string::npos) << r.out;
}

// A gain set on the command line runs, is written into the run's
// controller.yaml and scenario.yaml, and that scenario runs the same again.
TEST(Cli, SetGainsRunAndTheWrittenScenarioRunsThemAgain) {
  const std::string out = Temp("cli_set"), again = Temp("cli_set_again");
  const std::string push = "push --force 100 --duration 0.5 --heading 30 --sim-time 2.5 ";
  mstep::test::CliResult r = RunCli(push + "--set stepping.alpha=0.4 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(Read(out + "/controller.yaml").find("alpha: 0.4"), std::string::npos);
  EXPECT_NE(Read(out + "/scenario.yaml").find("stepping.alpha: 0.4"), std::string::npos);
  r = RunCli("run " + out + "/scenario.yaml --out " + again);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(Read(out + "/log.csv"), Read(again + "/log.csv"));
  r = RunCli(push + "--out " + again);  // the shipped alpha: another run
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(Read(out + "/log.csv"), Read(again + "/log.csv"));
  // A sweep writes the gains its pushes ran with.
  const std::string sweep = Temp("cli_set_sweep");
  r = RunCli(
      "sweep --heading 30 --forces 100:100:10 --sim-time 1.2 --set stepping.alpha=0.4 --out " +
      sweep);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(Read(sweep + "/controller.yaml").find("alpha: 0.4"), std::string::npos);
}

TEST(Cli, SweepProgressInALogIsALineAtATime) {
  // Not on a terminal (here, a pipe): no carriage returns, one line per step
  // of the count (a tenth of the sweep, at least one push), the last once.
  const std::string out = Temp("cli_sweep_progress");
  const mstep::test::CliResult r = RunCli(
      "sweep --headings 0:90:90 --forces 10:10:10 --times 0.5,0.6 --sim-time 1 --workers 1 "
      "--out " +
      out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find('\r'), std::string::npos) << r.out;
  EXPECT_NE(
      r.out.find("sweep: 1/4 pushes\nsweep: 2/4 pushes\nsweep: 3/4 pushes\nsweep: 4/4 pushes\n"),
      std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("4/4 pushes"), r.out.rfind("4/4 pushes")) << r.out;
  // The limits per heading, printed and in limits.md, alike.
  const std::string table = Read(out + "/limits.md");
  EXPECT_NE(table.find("| heading | stepping |"), std::string::npos) << table;
  EXPECT_NE(r.out.find(table), std::string::npos) << r.out;
}

TEST(Cli, AMujocoWarningInASweepNamesThePush) {
  // A 30 ms step stands still and is unstable under a 300 N push: MuJoCo
  // warns, and the warning says which of the sweep's pushes it came from.
  const std::string robot = mstep::test::EditedRobot("cli_coarse", [](std::string xml) {
    return xml.replace(xml.find("timestep=\"0.001\""), 16, "timestep=\"0.03\"");
  });
  const std::string out = Temp("cli_sweep_unstable");
  const mstep::test::CliResult r =
      RunCli("sweep --robot " + robot +
             " --headings 0 --forces 0,300 --times 0.5 --sim-time 5 --workers 2 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("mstep: warning: MuJoCo (push at 0°, 300 N for 0.5 s from 0.5 s, "
                       "stepping): "),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("MuJoCo (push at 0°, 0 N"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("mstep: warning: MuJoCo: "), std::string::npos) << r.out;
}

// MuJoCo's warnings while a robot loads are printed once it has loaded; a
// robot that cannot load says why in one line, not after a warning of it.
TEST(Cli, AModelThatCannotLoadSaysWhyInOneLineAndOneThatLoadsKeepsItsWarnings) {
  const std::string bad = mstep::test::EditedRobot("cli_nan_step", [](std::string xml) {
    return xml.replace(xml.find("timestep=\"0.001\""), 16, "timestep=\"nan\"");
  });
  const mstep::test::CliResult no = RunCli("check " + bad);
  EXPECT_EQ(no.code, 2);
  EXPECT_EQ(std::count(no.out.begin(), no.out.end(), '\n'), 1) << no.out;
  EXPECT_NE(no.out.find("option timestep: expected a finite number > 0, got nan"),
            std::string::npos)
      << no.out;
  const std::string warned = mstep::test::EditedRobot("cli_nan_comment", [](std::string xml) {
    return xml.replace(xml.find("<option"), 0,
                       "<custom><numeric name=\"unused\" data=\"nan\"/></custom>\n  ");
  });
  const mstep::test::CliResult yes = RunCli("check " + warned);
  EXPECT_EQ(yes.code, 0) << yes.out;
  EXPECT_EQ(yes.out.rfind("mstep: warning: MuJoCo: XML contains a 'NaN'", 0), 0u) << yes.out;
}

TEST(Cli, BadInputExitsWithTwoAndOneLine) {
  auto expect_bad = [](const std::string& args, const std::string& needle) {
    const mstep::test::CliResult r = RunCli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(needle), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  };
  const std::string out = " --out " + Temp("cli_bad");
  expect_bad("push --force 30 --duration -1 --heading 0" + out,
             "--duration: expected a number >= 0");
  expect_bad("push --force nan --duration 1 --heading 0" + out, "--force");
  expect_bad("push --force 30 --duration 1 --heading 0 --controller /no/such.yaml" + out,
             "/no/such.yaml");
  expect_bad("push --force 30 --duration 1 --heading 0 --priority up" + out, "--priority");
  expect_bad("sweep --forces 60:70:10 --controller /no/gains.yaml" + out,
             "sweep: --controller: file not found: /no/gains.yaml");
  expect_bad("run /no/scenario.yaml" + out, "/no/scenario.yaml: cannot open file");
  expect_bad("bench --samples 0", "bench: --samples: expected a whole number >= 1");
  for (const char* v : {"-1", "nan", "inf"})
    expect_bad(std::string("bench --delta-v ") + v,
               "bench: --delta-v: expected a finite number >= 0 (m/s)");
  const std::string bad = Temp("cli_bad.yaml");
  std::ofstream(bad) << "pushes:\n  - {time: 1, duration: 0.5, force: 10, heading: 3}\n";
  expect_bad("run " + bad + out,
             "pushes[0].heading: unknown key; did you mean pushes[0].heading_deg?");
  expect_bad("stand-pose " MSTEP_SOURCE_DIR "/models/humanoid56.yaml --knee-bend -0.2",
             "stand-pose: --knee-bend: expected a finite number >= 0");
  expect_bad("stand-pose " MSTEP_SOURCE_DIR "/models/humanoid56.yaml --knee-bend 3",
             "knee_bend: 3 rad is beyond the range of the knee knee_left");
  expect_bad("stand-pose /no/robot.yaml", "stand-pose: file not found: /no/robot.yaml");
  expect_bad("stand-pose " MSTEP_SOURCE_DIR "/models",
             "stand-pose: expected a file, got a folder: ");
  expect_bad("check " MSTEP_SOURCE_DIR "/models", "check: expected a file, got a folder: ");
  expect_bad("push --force 30 --duration 1 --heading 0 --set stepping.nope=1" + out,
             "push: --set: stepping.nope: unknown key");
  expect_bad("push --force 30 --duration 1 --heading 0 --set stepping.swing_kp=600" + out,
             "push: --set: stepping.swing_kp: unknown key; did you mean tasks.swing_kp?");
  expect_bad("sweep --forces 60:70:10 --set stepping.alpha" + out,
             "sweep: --set: expected KEY=VALUE (e.g. stepping.leg_use=1.0), got 'stepping.alpha'");
  expect_bad("sweep --forces 60:70:10 --times 0.05 --sim-time 0.1 --ray" + out,
             "sweep: --ray: expected the mstep command that pip installs, with Ray");
  expect_bad("tune --robot " MSTEP_SOURCE_DIR "/models/humanoid56.yaml --ray" + out,
             "tune: --ray: expected the mstep command that pip installs, with Ray");
  expect_bad("tune --robot /no/robot.yaml" + out, "tune: --robot: file not found: /no/robot.yaml");
  const std::string h56 = " --robot " MSTEP_SOURCE_DIR "/models/humanoid56.yaml";
  expect_bad("tune" + h56 + " --candidates landing_depth,stiffer" + out,
             "tune: --candidates: unknown candidate 'stiffer' (expected landing_depth, ");
  expect_bad("tune" + h56 + " --speeds 1.0,0.5" + out,
             "tune: --speeds: expected ascending speeds > 0 (m/s)");
  expect_bad("tune" + h56 + " --min-gain 1.5" + out,
             "tune: --min-gain: expected a fraction from 0 to below 1");
  expect_bad("fly", "mstep: error:");
  // A folder where a file is expected (the YAML reader would throw from inside the stream).
  expect_bad("push --force 30 --duration 1 --heading 0 --robot " MSTEP_SOURCE_DIR "/models" + out,
             "push: --robot: expected a file, got a folder");
  expect_bad("run " MSTEP_SOURCE_DIR "/scenarios" + out,
             "scenarios: expected a file, got a folder");
  std::ofstream(bad) << "robot: " MSTEP_SOURCE_DIR "/models\n";
  expect_bad("run " + bad + out, "cli_bad.yaml: robot: expected a file, got a folder");
  // A push after the run's end would never happen: the run would be judged without it.
  expect_bad("push --force 30 --duration 1 --heading 0 --time 5 --sim-time 3" + out,
             "push: --time: expected a time before --sim-time (3 s)");
  std::ofstream(bad) << "sim_time: 2\npushes:\n  - {time: 3, duration: 0.5, force: 10}\n";
  expect_bad("run " + bad + out, "pushes[0].time: expected a time before sim_time (2 s), got 3");
  // A pushed body not in the robot: the scenario file or the option, the push, a suggestion.
  std::ofstream(bad) << "sim_time: 2\npushes:\n  - {time: 1, duration: 0.2, force: 10}\n"
                        "  - {time: 1, duration: 0.2, force: 10, body: pelvs}\n";
  expect_bad("run " + bad + out,
             "cli_bad.yaml: pushes[1].body: no body named 'pelvs' in the robot (");
  expect_bad("run " + bad + out, "humanoid56.yaml); did you mean 'pelvis'?");
  expect_bad("push --force 30 --duration 0.2 --heading 0 --body hip --sim-time 2" + out,
             "push: --body: no body named 'hip' in the robot (");
  // A run longer than an hour is taken for a slip, not run for max_wall_time.
  expect_bad("push --force 30 --duration 1 --heading 0 --sim-time 1e9" + out,
             "push: --sim-time: expected at most 3600 s, got 1e+09");
  expect_bad("sweep --forces 10 --sim-time 4000" + out,
             "sweep: --sim-time: expected at most 3600 s, got 4000");
  std::ofstream(bad) << "sim_time: 1e300\n";
  expect_bad("run " + bad + out, "cli_bad.yaml: sim_time: expected at most 3600 s, got 1e+300");
  expect_bad("sweep --forces 10 --times 1,5 --sim-time 3" + out,
             "sweep: --times: expected start times before --sim-time (3 s)");
  // Flags that contradict each other.
  expect_bad("sweep --forces 10 --heading 0 --headings 0,90" + out,
             "mstep: error: sweep: --heading excludes --headings");
  expect_bad("sweep --forces 10 --both --no-stepping" + out,
             "sweep: --no-stepping excludes --both");
  // A list given as nothing, or a value given twice (which would run its pushes twice).
  expect_bad("sweep --forces 10 --headings ''" + out,
             "mstep: error: sweep: --headings: expected a list of numbers, got nothing");
  expect_bad("sweep --forces 10 --times 1,1" + out, "sweep: --times: 1 given twice");
  expect_bad("sweep --forces 10 --headings 0,90,360" + out,
             "sweep: --headings: 360 given twice (the same heading as 0)");
  expect_bad("view --frames -1", "view: --frames: expected a number of frames >= 0, got -1");
  const std::string demo = " " MSTEP_SOURCE_DIR "/scenarios/demo.yaml";
  expect_bad("render" + demo + " --fps abc" + out,
             "render: --fps: expected a whole number, got 'abc'");
  // CLI11's own errors, put as mstep's: the command, the option, what was expected.
  expect_bad("push --force abc --duration 1 --heading 0" + out,
             "mstep: error: push: --force: expected a number, got 'abc'");
  expect_bad("bench --samples 1.5",
             "mstep: error: bench: --samples: expected a whole number, got '1.5'");
  expect_bad("push --force 30 --heading 0" + out,
             "mstep: error: push: --duration: required, not given");
  expect_bad("", "mstep: error: expected a command: run, push, render");
  expect_bad("view --frames abc",
             "mstep: error: view: --frames: expected a whole number, got 'abc'");
  // A command after an unknown option: CLI11's own word, not "expected a command".
  expect_bad("--fast run" + demo + out, "mstep: error: The following argument");
  expect_bad("render" + demo + " --width 5000" + out,
             "render: --width: expected 64 to 1280 pixels, got 5000");
  // A misspelled option is named, not hidden behind a required one it leaves out.
  expect_bad("push --forse 30 --duration 1 --heading 0" + out,
             "push: unknown option --forse; did you mean --force?");
  expect_bad("sweep --forces 10 --no-steping" + out,
             "sweep: unknown option --no-steping; did you mean --no-stepping?");
  expect_bad("pussh --force 30", "unknown command 'pussh'; did you mean push?");
}

// A scenario's paths are relative to it; the scenario.yaml a run writes holds
// them absolute, so it runs again from any folder.
TEST(Cli, AScenarioWithRelativePathsRunsAgainFromItsRunFolder) {
  namespace fs = std::filesystem;
  const std::string dir = Temp("cli_relative");
  fs::create_directories(dir + "/scenarios");
  fs::create_directories(dir + "/models");
  for (const char* f : {"humanoid56.yaml", "humanoid56.xml"})
    fs::copy_file(MSTEP_SOURCE_DIR "/models/" + std::string(f), dir + "/models/" + f,
                  fs::copy_options::overwrite_existing);
  std::ofstream(dir + "/scenarios/push.yaml")
      << "robot: ../models/humanoid56.yaml\nsim_time: 1.5\n"
         "pushes:\n  - {time: 0.5, duration: 0.2, force: 40, heading_deg: 0}\n";
  mstep::test::CliResult r = RunCli("run " + dir + "/scenarios/push.yaml --out " + dir + "/first");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string saved = Read(dir + "/first/scenario.yaml");
  EXPECT_NE(saved.find("robot: " +
                       fs::absolute(dir + "/models/humanoid56.yaml").lexically_normal().string()),
            std::string::npos)
      << saved;
  r = RunCli("run " + dir + "/first/scenario.yaml --out " + dir + "/again");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(Read(dir + "/first/log.csv"), Read(dir + "/again/log.csv"));
}

// run, render and view take the scenario's robot, gains file and gains from
// the command line; the scenario.yaml written holds them, and runs the same.
TEST(Cli, RunTakesTheRobotGainsFileAndGainsFromTheCommandLine) {
  namespace fs = std::filesystem;
  const std::string dir = Temp("cli_overrides");
  fs::create_directories(dir + "/mine");
  for (const char* f : {"models/humanoid56.yaml", "models/humanoid56.xml", "config/paper.yaml"})
    fs::copy_file(MSTEP_SOURCE_DIR "/" + std::string(f),
                  dir + "/mine/" + fs::path(f).filename().string(),
                  fs::copy_options::overwrite_existing);
  const std::string scenario = dir + "/push.yaml";
  std::ofstream(scenario)
      << "sim_time: 1.5\ngains: {stepping.alpha: 0.4, tasks.swing_kp: 500}\n"
         "pushes:\n  - {time: 0.5, duration: 0.3, force: 120, heading_deg: 30}\n";
  const std::string mine = " --robot " + dir + "/mine/humanoid56.yaml --controller " + dir +
                           "/mine/paper.yaml --set stepping.alpha=0.3";
  mstep::test::CliResult r = RunCli("run " + scenario + mine + " --out " + dir + "/first");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string saved = Read(dir + "/first/scenario.yaml");
  const std::string mine_dir = fs::absolute(dir + "/mine").lexically_normal().string();
  EXPECT_NE(saved.find("robot: " + mine_dir + "/humanoid56.yaml"), std::string::npos) << saved;
  EXPECT_NE(saved.find("controller: " + mine_dir + "/paper.yaml"), std::string::npos) << saved;
  EXPECT_NE(saved.find("stepping.alpha: 0.3"), std::string::npos) << saved;
  EXPECT_EQ(saved.find("stepping.alpha: 0.4"), std::string::npos) << saved;  // replaced, not twice
  EXPECT_NE(saved.find("tasks.swing_kp: 500"), std::string::npos) << saved;  // the scenario's kept
  EXPECT_NE(Read(dir + "/first/controller.yaml").find("alpha: 0.3"), std::string::npos);
  r = RunCli("run " + dir + "/first/scenario.yaml --out " + dir + "/again");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(Read(dir + "/first/log.csv"), Read(dir + "/again/log.csv"));
  r = RunCli("run " + scenario + " --out " + dir + "/as_written");  // alpha 0.4: another run
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(Read(dir + "/first/log.csv"), Read(dir + "/as_written/log.csv"));
  // A scenario whose robot is gone (a run folder from another machine) runs
  // with the robot given; without it, the scenario's key is named.
  const std::string moved = dir + "/moved.yaml";
  std::ofstream(moved) << "robot: " << dir << "/gone/humanoid56.yaml\nsim_time: 0.2\n";
  r = RunCli("run " + moved + " --robot " + dir + "/mine/humanoid56.yaml --out " + dir + "/moved");
  EXPECT_EQ(r.code, 0) << r.out;
  r = RunCli("run " + moved + " --out " + dir + "/moved");
  EXPECT_EQ(r.out, "mstep: error: " + moved + ": robot: file not found: " + dir +
                       "/gone/humanoid56.yaml\n");
  // A gain set twice is the last one given, once.
  r = RunCli(
      "push --force 10 --duration 0.1 --heading 0 --time 0.1 --sim-time 0.2 --set "
      "stepping.alpha=0.3 "
      "--set stepping.alpha=0.35 --out " +
      dir + "/twice");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string twice = Read(dir + "/twice/scenario.yaml");
  EXPECT_NE(twice.find("stepping.alpha: 0.35"), std::string::npos) << twice;
  EXPECT_EQ(twice.find("stepping.alpha: 0.3\n"), std::string::npos) << twice;
  r = RunCli("run " + dir + "/twice/scenario.yaml --out " + dir + "/twice_again");
  EXPECT_EQ(r.code, 0) << r.out;
  for (const std::string command : {"run", "render", "view"}) {
    const std::string out = command == "view" ? " --frames 1" : " --out " + dir + "/bad";
    r = RunCli(command + " " + scenario + " --robot " + dir + "/none.yaml" + out);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.out,
              "mstep: error: " + command + ": --robot: file not found: " + dir + "/none.yaml\n");
    r = RunCli(command + " " + scenario + " --set stepping.alfa=1" + out);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.out, "mstep: error: " + command + ": --set: stepping.alfa: unknown key\n");
  }
}

TEST(Cli, CheckPrintsWhatItFoundInTheRobot) {
  const mstep::test::CliResult r = RunCli("check " MSTEP_SOURCE_DIR "/models/humanoid56.yaml");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* found :
       {"mass: 56.00 kg", "nv: 39", "nu: 33", "pelvis: pelvis (free joint)", "trunk: chest",
        "left foot: foot_left, sole 0.220 x 0.090 m", "right foot: foot_right",
        "upper body: waist, chest, neck", "33 motors", "stance: 0.180 m",
        // the gains file's lengths for it: 0.56 x half the stance, ...
        "stepping lengths (paper.yaml): alpha 0.050 m, min step width 0.216 m",
        // the reference robot of the file's times: unscaled
        "time scale (paper.yaml): 1.000 (standing CoM 0.870 m"})
    EXPECT_NE(r.out.find(found), std::string::npos) << found << " in\n" << r.out;
  // A robot that cannot be used: exit 2, one line saying why.
  const std::string bad = mstep::test::TempDir() + "/no_pelvis.yaml";
  std::ofstream(bad)
      << "mjcf: " MSTEP_SOURCE_DIR
         "/models/humanoid56.xml\ndefault_pose_key: stand\n"
         "pelvis: hips\ntrunk: chest\nfeet: {left: {body: foot_left, sole_size: [0.2, 0.1]},"
         " right: {body: foot_right, sole_size: [0.2, 0.1]}}\n";
  const mstep::test::CliResult no = RunCli("check " + bad);
  EXPECT_EQ(no.code, 2) << no.out;
  EXPECT_NE(no.out.find("pelvis: no body named 'hips'"), std::string::npos) << no.out;
  EXPECT_EQ(no.out.find('\n'), no.out.size() - 1) << no.out;
}

// Menagerie's humanoids: what mstep check finds in their short descriptions.
TEST(Cli, CheckFindsTheMenagerieRobots) {
  const struct {
    const char* robot;
    std::vector<std::string> found;
  } robots[] = {
      {"unitree_g1",
       {"nv: 35  nu: 29", "pelvis: pelvis (free joint)", "trunk: torso_link",
        "left foot: left_ankle_roll_link, sole 0.170 x 0.060 m",
        "sole from the lowest points of 4 geoms of left_ankle_roll_link",
        "right foot: right_ankle_roll_link", "knee: left_knee_joint",
        "standing pose: computed: soles flat, CoM over their middle, knees bent 0.3 rad",
        "upper body: waist_yaw_joint, waist_roll_joint, waist_pitch_joint, "
        "left_shoulder_pitch_joint",
        "converted to torque motors: 29", "left_knee_joint: position servo -> motor, ±139 N m",
        "(it has no floor: mstep adds one)", "hip width: 0.129 m",
        "knee: left_knee_joint\n  ankle roll: left_ankle_roll_joint\n",
        "leg joints' speed: no damping slows them\n"}},
      {"unitree_h1",
       {"nv: 25  nu: 19", "pelvis: pelvis (free joint)", "trunk: torso_link",
        "left foot: left_ankle_link, sole 0.175 x 0.060 m",
        "sole from the lowest points of 3 geoms of left_ankle_link", "right foot: right_ankle_link",
        "knee: right_knee", "upper body: torso, left_shoulder_pitch", "19 motors",
        "leg joints' speed: at most 40.00 rad/s for left_ankle, whose damping (1 N m s/rad) then "
        "takes its whole torque limit (40 N m)",
        "knee: left_knee\n  ankle roll: none\n",
        "no joint below a knee rolls its sole (a pitch-only ankle)",
        "gain of its own (the description's controller:): stepping.landing_depth 0.094",
        "landing depth 0.083 m",
        // √(0.997 m / 0.870 m): its CoM stands higher, its times are longer
        "time scale (paper.yaml): 1.070 (standing CoM 0.997 m"}},
      {"booster_t1",
       {"nv: 29  nu: 23", "pelvis: Trunk (free joint)",
        "left foot: left_foot_link, sole 0.223 x 0.100 m", "converted to torque motors: 23",
        "Left_Ankle_Pitch: position servo -> motor, ±20 N m", "ankle roll: Left_Ankle_Roll\n",
        "waist: Waist (between the pelvis and the legs: the upper body turns on it)",
        "gain of its own (the description's controller:): stepping.landing_depth 0.094"}},
      {"apptronik_apollo",
       {"nv: 38  nu: 32", "timestep: 0.002 s", "left foot: l_foot_link, sole 0.200 x 0.085 m",
        "sole from the lowest points of 1 geom of l_foot_link: collision_l_sole",
        "converted to torque motors: 32", "ankle roll: l_ankle_ie\n",
        // Its hips' damping caps their rotation, roll and pitch (171, 153, 92 N m s/rad).
        "leg joints' speed: at most 0.70 rad/s for l_hip_ie",
        "(6.47 rad/s): l_hip_ie 0.70, l_hip_aa 3.23, l_hip_fe 3.72, r_hip_ie 0.70, r_hip_aa 3.23, "
        "r_hip_fe 3.72 rad/s",
        "gain of its own (the description's controller:): stepping.landing_depth 0.094"}},
      {"berkeley_humanoid",
       {"nv: 18  nu: 12", "pelvis: torso (free joint)", "trunk: torso",
        "standing pose: stand_pose " MSTEP_SOURCE_DIR "/models/berkeley_humanoid_stand.yaml",
        "left foot: ll_faa, sole 0.160 x 0.055 m", "the foot frame is rotated from the sole's",
        "upper body: none (0 dofs)", "converted to torque motors: 12",
        "LL_FAA: position servo -> motor, ±5 N m"}},
      {"robotis_op3",
       {"nv: 26  nu: 20", "pelvis: body_link (free joint)",
        "standing pose: computed: soles flat, CoM over their middle, knees bent 0.3 rad",
        "left foot: l_ank_roll_link, sole 0.127 x 0.078 m",
        "sole from the lowest points of 2 geoms of l_ank_roll_link", "knee: l_knee",
        "converted to torque motors: 20", "time scale (paper.yaml): 0.559 (standing CoM 0.272 m",
        // Every leg joint: 5 N m against 1.084 N m s/rad.
        "leg joints' speed: at most 4.61 rad/s for l_hip_yaw",
        "(12.02 rad/s): l_hip_yaw 4.61, l_hip_roll 4.61, l_hip_pitch 4.61, l_knee 4.61, "
        "r_hip_yaw 4.61, r_hip_roll 4.61, r_hip_pitch 4.61, r_knee 4.61 rad/s;"}},
      // MuJoCo Playground's feet-only variants, from the same package.
      {"playground_g1",
       {"/mujoco_playground/_src/locomotion/g1/xmls/scene_mjx_feetonly_flat_terrain.xml\n",
        "nv: 35  nu: 29", "left foot: left_ankle_roll_link, sole 0.180 x 0.060 m",
        "sole from the lowest points of 1 geom of left_ankle_roll_link: left_foot\n",
        "converted to torque motors: 29"}},
      {"playground_h1",
       {"/mujoco_playground/_src/locomotion/h1/xmls/scene_mjx_feetonly.xml\n", "timestep: 0.004 s",
        "sole from the lowest points of 3 geoms of left_ankle_link: left_foot1, left_foot2, "
        "left_foot3",
        "converted to torque motors: 19",
        "gain of its own (the description's controller:): tasks.momentum_weight 300"}},
      {"playground_t1",
       {"/mujoco_playground/_src/locomotion/t1/xmls/scene_mjx_feetonly_flat_terrain.xml\n",
        "nv: 29  nu: 23",
        "sole from the lowest points of 4 geoms of left_foot_link: left_foot_1, left_foot_2, "
        "left_foot_3, left_foot_4",
        "converted to torque motors: 23",
        "gain of its own (the description's controller:): stepping.lift_unloading 0.1"}},
      // Its sole boxes, pitched 10° in qpos0, laid flat without a keyframe.
      {"playground_berkeley_humanoid",
       {"/mujoco_playground/_src/locomotion/berkeley_humanoid/xmls/"
        "scene_mjx_feetonly_flat_terrain.xml\n",
        "standing pose: computed: soles flat, CoM over their middle, knees bent 0.3 rad",
        "left foot: ll_faa, sole 0.160 x 0.055 m",
        "sole from the lowest points of 1 geom of ll_faa: l_foot1, in the plane of l_foot1's face, "
        "tilted 10.0° in the model's pose",
        "converted to torque motors: 12",
        "gain of its own (the description's controller:): stepping.loose_foot_steps true"}},
  };
  for (const auto& robot : robots) {
    const mstep::test::CliResult r =
        RunCli(std::string("check " MSTEP_SOURCE_DIR "/models/") + robot.robot + ".yaml");
    ASSERT_EQ(r.code, 0) << r.out;
    for (const std::string& found : robot.found)
      EXPECT_NE(r.out.find(found), std::string::npos) << found << " in\n" << r.out;
    // Only the H1's ankles turn about the pitch axis alone.
    const bool pitch_only = std::string(robot.robot).find("_h1") != std::string::npos;
    EXPECT_EQ(r.out.find("(a pitch-only ankle)") != std::string::npos, pitch_only) << r.out;
    // Only the Apollo's and the OP3's damping caps hips or knees below what a step asks.
    const bool slow_legs =
        std::string(robot.robot) == "apptronik_apollo" || std::string(robot.robot) == "robotis_op3";
    const std::size_t warning = r.out.find("warning");
    EXPECT_EQ(warning != std::string::npos, slow_legs) << r.out;
    if (slow_legs) {
      EXPECT_EQ(r.out.find("warning: hip and knee joints whose damping takes their whole torque "
                           "limit below 2 rad in the robot's pendulum time"),
                warning)
          << r.out;
      EXPECT_EQ(r.out.find("warning", warning + 1), std::string::npos) << r.out;
    }
  }
  // Without the models: exit 2, one line saying what to install.
  const std::string empty = Temp("no_menagerie");
  std::filesystem::create_directories(empty);
  const mstep::test::CliResult no =
      RunCli("check " MSTEP_SOURCE_DIR "/models/unitree_g1.yaml", "MSTEP_MENAGERIE_DIR=" + empty);
  EXPECT_EQ(no.code, 2) << no.out;
  EXPECT_NE(no.out.find("unitree_g1.yaml: mjcf: menagerie:unitree_g1/g1.xml: file not found"),
            std::string::npos)
      << no.out;
  EXPECT_EQ(std::count(no.out.begin(), no.out.end(), '\n'), 1) << no.out;
  // A gain of its own that the gains file does not have: exit 2, one line naming it.
  const std::string bad = Temp("bad_own_gain.yaml");
  std::ofstream(bad) << "mjcf: menagerie:unitree_h1/h1.xml\npelvis: pelvis\ntrunk: torso_link\n"
                        "feet: {left: {body: left_ankle_link}, right: {body: right_ankle_link}}\n"
                        "controller: {stepping.landing_dept: 0.094}\n";
  const mstep::test::CliResult own = RunCli("check " + bad);
  EXPECT_EQ(own.code, 2) << own.out;
  EXPECT_NE(own.out.find(bad + ": controller: stepping.landing_dept: unknown key"),
            std::string::npos)
      << own.out;
  EXPECT_EQ(std::count(own.out.begin(), own.out.end(), '\n'), 1) << own.out;
}

// humanoid56's description, naming `xml` (its MJCF, changed), written into dir;
// returns the description's path.
std::string WriteHumanoid56(const std::string& dir, const std::string& xml) {
  std::ofstream(dir + "/robot.xml") << xml;
  std::string desc = Read(MSTEP_SOURCE_DIR "/models/humanoid56.yaml");
  desc.replace(desc.find("humanoid56.xml"), 14, "robot.xml");
  std::ofstream(dir + "/robot.yaml") << desc;
  return dir + "/robot.yaml";
}

TEST(Cli, CheckWarnsOfAJointWithoutAnActuator) {
  // humanoid56 with the waist's three motors taken out: it loads, and the
  // waist is reported as passive.
  const std::string dir = Temp("no_waist_motors");
  std::filesystem::create_directories(dir);
  std::string xml = Read(MSTEP_SOURCE_DIR "/models/humanoid56.xml");
  for (const char* axis : {"x", "y", "z"}) {
    const std::size_t at = xml.find(std::string("<motor name=\"waist_") + axis + "\"");
    ASSERT_NE(at, std::string::npos);
    xml.erase(at, xml.find("/>", at) + 2 - at);
  }
  const mstep::test::CliResult r = RunCli("check " + WriteHumanoid56(dir, xml));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("nu: 30"), std::string::npos) << r.out;
  EXPECT_NE(
      r.out.find("warning: joint waist has no actuator (on some dof): it stays passive (planned at "
                 "zero torque)\n"),
      std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("warning: joint chest"), std::string::npos) << r.out;
}

TEST(Cli, CheckPrintsTheToesAndWarnsOfAToeTooLightToHold) {
  // humanoid56 with a toe on each foot (test::WithToes), the feet named by
  // their foot bodies alone: the toes are the feet's, held by a servo as
  // stiff as the robot's weight at their 3 cm lever asks (0.02 rad), and
  // without armature too light to be held so at the 1 ms time step.
  for (const double armature : {0.01, 0.0}) {
    const std::string dir = Temp(armature > 0 ? "toes" : "light_toes");
    std::filesystem::create_directories(dir);
    const std::string xml =
        mstep::test::WithToes(Read(MSTEP_SOURCE_DIR "/models/humanoid56.xml"), true, armature);
    const mstep::test::CliResult r = RunCli("check " + WriteHumanoid56(dir, xml));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("  toes: toe_left (the foot body carries them: held at the standing "
                         "pose)\n"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("warning: toe_left carried by foot_left on a joint but not among "
                         "feet.left.bodies: its contact with the ground is not the foot's, and "
                         "is taken for a fall\n"),
              std::string::npos)
        << r.out;
    EXPECT_EQ(r.out.find("upper body: waist, chest, neck, shoulder_left, elbow_left, wrist_left, "
                         "shoulder_right, elbow_right, wrist_right (19 dofs)\n"),
              r.out.find("upper body:"))
        << r.out;
    const std::size_t warning = r.out.find("warning: toe_right's inertia");
    if (armature > 0) {
      // 56 kg x 9.81 m/s² x 0.03 m / 0.02 rad.
      EXPECT_NE(r.out.find("toe servo (paper.yaml): toe_right 824 N m/rad"), std::string::npos)
          << r.out;
      EXPECT_EQ(warning, std::string::npos) << r.out;
    } else {
      EXPECT_NE(warning, std::string::npos) << r.out;
      EXPECT_NE(r.out.find("under the 824 that holds the robot's weight at its lever (0.030 m)"),
                std::string::npos)
          << r.out;
    }
  }
}

TEST(Cli, CheckWarnsOfEqualityConstraintsOnTheRobot) {
  // humanoid56 with its elbows coupled and its hands joined (closed loops the
  // controller does not plan for), a weld switched off, and a box welded to
  // the world beside it: only the two on the robot are reported.
  const std::string dir = Temp("equality");
  std::filesystem::create_directories(dir);
  std::string xml = Read(MSTEP_SOURCE_DIR "/models/humanoid56.xml");
  const std::size_t world_end = xml.rfind("</worldbody>");
  ASSERT_NE(world_end, std::string::npos);
  xml.insert(world_end,
             "<body name=\"post\" pos=\"2 0 0.5\"><freejoint/>"
             "<geom type=\"box\" size=\"0.1 0.1 0.1\" mass=\"1\"/></body>");
  xml.insert(xml.rfind("</mujoco>"),
             "<equality><joint name=\"elbows\" joint1=\"elbow_left\" joint2=\"elbow_right\"/>"
             "<connect name=\"hands\" body1=\"hand_left\" body2=\"hand_right\" "
             "anchor=\"0 0 0\"/>"
             "<weld name=\"pinned\" body1=\"pelvis\" active=\"false\"/>"
             "<weld name=\"post_fixed\" body1=\"post\"/></equality>");
  const mstep::test::CliResult r = RunCli("check " + WriteHumanoid56(dir, xml));
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string tail =
      " acts on the robot: MuJoCo enforces it, the controller plans without it (as a tree)\n";
  EXPECT_NE(
      r.out.find("warning: equality constraint elbows (joint: elbow_left, elbow_right)" + tail),
      std::string::npos)
      << r.out;
  EXPECT_NE(
      r.out.find("warning: equality constraint hands (connect: hand_left, hand_right)" + tail),
      std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("pinned"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("post_fixed"), std::string::npos) << r.out;
  // The shipped robot has none.
  const mstep::test::CliResult plain = RunCli("check " MSTEP_SOURCE_DIR "/models/humanoid56.yaml");
  ASSERT_EQ(plain.code, 0) << plain.out;
  EXPECT_EQ(plain.out.find("equality"), std::string::npos) << plain.out;
}

TEST(Cli, StandPoseWritesAKeyframeOrAFileTheDescriptionNames) {
  const std::string h1 = MSTEP_SOURCE_DIR "/models/unitree_h1.yaml";
  const mstep::test::CliResult xml = RunCli("stand-pose " + h1);
  ASSERT_EQ(xml.code, 0) << xml.out;
  EXPECT_NE(xml.out.find("<keyframe>\n  <key name=\"mstep_stand\" qpos=\"0 0 1.03"),
            std::string::npos)
      << xml.out;
  const std::string dir = Temp("stand_pose");
  std::filesystem::create_directories(dir);
  const mstep::test::CliResult yaml =
      RunCli("stand-pose " + h1 + " --knee-bend 0.5 --out " + dir + "/h1_stand.yaml");
  ASSERT_EQ(yaml.code, 0) << yaml.out;
  // A description naming the file stands in that pose.
  std::ofstream(dir + "/h1.yaml")
      << "mjcf: menagerie:unitree_h1/h1.xml\npelvis: pelvis\n"
         "trunk: torso_link\nstand_pose: h1_stand.yaml\n"
         "feet: {left: {body: left_ankle_link}, right: {body: right_ankle_link}}\n";
  const mstep::test::CliResult check = RunCli("check " + dir + "/h1.yaml");
  ASSERT_EQ(check.code, 0) << check.out;
  EXPECT_NE(
      check.out.find("standing pose: stand_pose " +
                     std::filesystem::path(dir + "/h1_stand.yaml").lexically_normal().string()),
      std::string::npos)
      << check.out;
  const mstep::RobotModel given = mstep::LoadRobot(dir + "/h1.yaml");
  mstep::RobotModel computed = mstep::LoadRobot(h1);
  const Eigen::VectorXd q = mstep::ComputeStandingPose(computed, 0.5, computed.default_qpos);
  EXPECT_EQ(given.default_qpos, q);
  const int knee = mstep::test::JointQpos(given, "left_knee");
  EXPECT_EQ(given.default_qpos[knee], 0.5);
  EXPECT_EQ(computed.default_qpos[knee], 0.3);
  // An MJCF keyframe whatever the case of its extension; not YAML as well.
  const std::string upper = dir + "/h1_stand.XML";
  ASSERT_EQ(RunCli("stand-pose " + h1 + " --out " + upper).code, 0);
  std::ifstream in(upper);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first.rfind("<!-- mstep stand-pose", 0), 0u) << first;
  const mstep::test::CliResult both = RunCli("stand-pose " + h1 + " --yaml --out " + upper);
  EXPECT_EQ(both.code, 2);
  EXPECT_EQ(both.out,
            "mstep: error: stand-pose: --yaml: excludes an --out ending .xml (an MJCF "
            "<keyframe>)\n");
}

// The number a JSON line gives for key.
static double JsonNumber(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\": ");
  EXPECT_NE(at, std::string::npos) << key << " in " << json;
  return at == std::string::npos ? NAN : std::strtod(json.c_str() + at + key.size() + 4, nullptr);
}

TEST(Cli, BenchPrintsJson) {
  const mstep::test::CliResult r = RunCli("bench --json --samples 200");
  ASSERT_EQ(r.code, 0) << r.out;
  // Each timing is a positive, finite number of microseconds.
  for (const char* key : {"controller_tick_us", "mj_step_us", "ratio", "robot_state_us"}) {
    const double v = JsonNumber(r.out, key);
    EXPECT_TRUE(std::isfinite(v) && v > 0) << key << " = " << v;
  }
  EXPECT_NE(r.out.find("\"solver_failures\": 0"), std::string::npos) << r.out;
}

TEST(Cli, BenchTimesStatesOfAStepUnderAPushScaledToTheRobot) {
  // The G1 (33 kg) under the push that gives it the default 0.75 m/s: it
  // steps and stays up, so the states timed include steps.
  const std::string g1 = MSTEP_SOURCE_DIR "/models/unitree_g1.yaml";
  const mstep::test::CliResult r = RunCli("bench --json --samples 1500 --robot " + g1);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NEAR(JsonNumber(r.out, "push_N"), 0.75 * mstep::LoadRobot(g1).mass / 0.5, 0.05);
  EXPECT_EQ(JsonNumber(r.out, "samples"), 1500);
  EXPECT_GT(JsonNumber(r.out, "stepping_samples"), 0);
  EXPECT_NE(r.out.find("\"fell\": false"), std::string::npos) << r.out;
  // 2.5 m/s is far past the 1.65 m/s it recovers forward: it falls, and the
  // bench says so and times the states up to the fall.
  const mstep::test::CliResult hard =
      RunCli("bench --json --samples 1500 --delta-v 2.5 --robot " + g1);
  ASSERT_EQ(hard.code, 0) << hard.out;
  EXPECT_NE(hard.out.find("\"fell\": true"), std::string::npos) << hard.out;
  EXPECT_LT(JsonNumber(hard.out, "samples"), 1500);
}

}  // namespace

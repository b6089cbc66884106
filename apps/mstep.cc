// mstep: reactive stepping of a pushed humanoid, from the command line.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "bench.h"
#include "commands.h"
#include "mstep/config.h"
#include "mstep/envelope.h"
#include "mstep/simulation.h"
#include "mstep/stepping_geometry.h"
#include "mstep/tune.h"
#include "mstep/viewer.h"
#include "paper_command.h"
#include "render_command.h"

namespace fs = std::filesystem;

namespace mstep {

namespace {
// A whole number in the range; the error says which it is not.
CLI::Validator WholeNumberIn(const RenderRange& range) {
  const int lo = range.lo, hi = range.hi;
  const std::string unit = range.unit;
  return CLI::Validator(
      [=](std::string& text) {
        int v = 0;
        const char* end = text.data() + text.size();
        const auto [p, ec] = std::from_chars(text.data(), end, v);
        if (ec != std::errc() || p != end) return "expected a whole number, got '" + text + "'";
        if (v < lo || v > hi) return fmt::format("expected {} to {}{}, got {}", lo, hi, unit, v);
        return std::string();
      },
      fmt::format("INT in [{} - {}]", lo, hi));
}

// A list of numbers given as nothing ("--headings ''") is an error, not the
// option left out.
const CLI::Validator kNonEmptyList(
    [](std::string& text) {
      return text.empty() ? std::string("expected a list of numbers, got nothing") : std::string();
    },
    "LIST");

// --robot, --controller and --set on a command that runs a scenario file.
void AddScenarioOverrides(CLI::App* command, ScenarioOverrides* o) {
  command->add_option("--robot", o->robot, "Robot description YAML, in place of the scenario's");
  command->add_option("--controller", o->controller,
                      "Controller gains YAML, in place of the scenario's");
  command->add_option("--set", o->set,
                      "A gain for this run, KEY=VALUE in the gains file's dotted keys "
                      "(e.g. stepping.leg_use=1.0); repeatable; over the scenario's gains and "
                      "the robot's own");
}

// A word of the command line that neither names a command nor an option of
// the command it follows, with the one it most likely misspells ("" when
// every word is known). CLI11 reports a missing required option before an
// unknown one, which would hide a misspelled --force behind "--force is
// required".
std::string UnknownWord(const CLI::App& app, int argc, const char* const* argv) {
  if (argc < 2 || argv[1][0] == '-') return "";
  std::vector<std::string> commands;
  const CLI::App* command = nullptr;
  for (const CLI::App* s : app.get_subcommands({})) {
    commands.push_back(s->get_name());
    if (s->get_name() == argv[1]) command = s;
  }
  auto near = [](const std::string& word, const std::vector<std::string>& words) {
    const std::string best = NearestWord(word, words);
    return best.empty() ? std::string() : "; did you mean " + best + "?";
  };
  if (command == nullptr)
    return fmt::format("unknown command '{}'{}", argv[1], near(argv[1], commands));
  std::vector<std::string> options;
  for (const CLI::Option* o : command->get_options({}))
    for (const std::string& name : o->get_lnames()) options.push_back("--" + name);
  for (int i = 2; i < argc; ++i) {
    const std::string word(argv[i]);
    if (word.size() < 3 || word.compare(0, 2, "--") != 0) continue;
    const std::string name = word.substr(0, word.find('='));
    if (std::find(options.begin(), options.end(), name) == options.end())
      return fmt::format("{}: unknown option {}{}", argv[1], name, near(name, options));
  }
  return "";
}

// A command-line error as one line in mstep's form, "COMMAND: OPTION: what
// was expected": CLI11's own wording ("Could not convert: --force = abc",
// "--duration is required") is put so, and the command named.
std::string ParseErrorLine(const CLI::App& app, const CLI::ParseError& e, int argc,
                           const char* const* argv) {
  if (std::string unknown = UnknownWord(app, argc, argv); !unknown.empty()) return unknown;
  const CLI::App* command = nullptr;
  for (const CLI::App* s : app.get_subcommands({}))
    if (argc >= 2 && s->get_name() == argv[1]) command = s;
  if (command == nullptr) {
    std::string names;
    bool given = false;  // a command, after something else (mstep --foo run ...)
    for (const CLI::App* s : app.get_subcommands({})) {
      names += (names.empty() ? "" : ", ") + s->get_name();
      for (int i = 1; i < argc; ++i) given |= s->get_name() == argv[i];
    }
    if (given) return e.what();
    return "expected a command: " + names + " (mstep --help)";
  }
  std::string line = e.what();
  const std::string convert = "Could not convert: ";
  if (line.compare(0, convert.size(), convert) == 0) {
    const std::string rest = line.substr(convert.size());
    const size_t eq = rest.find(" = ");
    const std::string name = rest.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : rest.substr(eq + 3);
    std::string expected = "a value of another kind";
    for (const CLI::Option* o : command->get_options({}))
      if (o->check_name(name)) {
        // "INT:FRAMES": the type, then the checks' names.
        const std::string type = o->get_type_name().substr(0, o->get_type_name().find(':'));
        if (type == "FLOAT") expected = "a number";
        if (type == "INT" || type == "UINT") expected = "a whole number";
      }
    line = fmt::format("{}: expected {}, got '{}'", name, expected, value);
  }
  const std::string required = " is required";
  if (line.size() > required.size() &&
      line.compare(line.size() - required.size(), required.size(), required) == 0)
    line = line.substr(0, line.size() - required.size()) + ": required, not given";
  const std::string prefix = command->get_name() + ": ";
  if (line.compare(0, prefix.size(), prefix) != 0) line = prefix + line;
  return line;
}
}  // namespace

int CliMain(int argc, const char* const* argv, bool parse_only) {
  // MuJoCo's messages on one line each; its errors (which end the process)
  // exit with 2, as bad input does. The handlers before are put back on
  // return, for a caller in the same process (the Python package).
  struct RestoreHandlers {
    void (*warning)(const char*) = mju_user_warning;
    void (*error)(const char*) = mju_user_error;
    ~RestoreHandlers() {
      mju_user_warning = warning;
      mju_user_error = error;
    }
  } restore;
  mju_user_warning = PrintMujocoWarning;  // in a sweep, naming the push
  mju_user_error = [](const char* msg) {
    fmt::print(stderr, "mstep: error: MuJoCo: {}\n", MujocoMessageLine(msg));
    std::fflush(stderr);
    std::_Exit(2);
  };
  CLI::App app{"mstep: trajectory-free reactive stepping of a humanoid (Choi et al.)"};
  app.require_subcommand(1);

  std::string scenario_path, out_dir;
  auto* run = app.add_subcommand("run", "Run a scenario file");
  run->add_option("scenario", scenario_path, "Scenario YAML")->required();
  run->add_option("--out", out_dir, "Output folder")->required();
  ScenarioOverrides run_overrides;
  AddScenarioOverrides(run, &run_overrides);

  double force = 0, duration = 0, heading = 0, push_time = 1.0, sim_time = 5.0;
  bool no_stepping = false, no_avoidance = false;
  std::string priority, robot, controller, body;
  auto* push = app.add_subcommand("push", "Push the standing robot once");
  push->add_option("--force", force, "Force (N)")->required();
  push->add_option("--duration", duration, "Duration (s)")->required();
  push->add_option("--heading", heading, "Heading (deg): 0 forward, 90 left")->required();
  push->add_option("--time", push_time, "Push start (s)");
  push->add_option("--sim-time", sim_time, "Simulated time (s)");
  push->add_option("--body", body, "Body pushed (default: the trunk)");
  push->add_flag("--no-stepping", no_stepping, "Postural balance only");
  push->add_flag("--no-collision-avoidance", no_avoidance, "No foot collision avoidance");
  push->add_option("--priority", priority, "Postural balance priority: linear or angular");
  push->add_option("--robot", robot, "Robot description YAML");
  push->add_option("--controller", controller, "Controller gains YAML");
  std::vector<std::string> push_set;
  push->add_option("--set", push_set,
                   "A gain for this run, KEY=VALUE in the gains file's dotted keys "
                   "(e.g. stepping.leg_use=1.0); repeatable; over the robot's own gains");
  push->add_option("--out", out_dir, "Output folder")->required();

  std::string render_scenario;
  RenderOptions render_options;
  auto* render = app.add_subcommand("render", "Render a scenario to MP4, key frames and a strip");
  render->add_option("scenario", render_scenario, "Scenario YAML")->required();
  render->add_option("--out", out_dir, "Output folder")->required();
  render->add_option("--fps", render_options.fps, "Frames per second")
      ->check(WholeNumberIn(kRenderFps))
      ->capture_default_str();
  render->add_option("--width", render_options.width, "Frame width (pixels)")
      ->check(WholeNumberIn(kRenderWidth))
      ->capture_default_str();
  render->add_option("--height", render_options.height, "Frame height (pixels)")
      ->check(WholeNumberIn(kRenderHeight))
      ->capture_default_str();
  render->add_option("--keyframes", render_options.keyframes, "Key frames in the strip")
      ->check(WholeNumberIn(kRenderKeyframes))
      ->capture_default_str();
  ScenarioOverrides render_overrides;
  AddScenarioOverrides(render, &render_overrides);

  std::string view_scenario;
  int view_frames = 0;
  auto* view = app.add_subcommand("view", "Watch a scenario live and push the robot");
  view->add_option("scenario", view_scenario, "Scenario YAML (default: standing, no push)");
  view->add_option("--frames", view_frames, "Close after this many frames (0: when closed)")
      ->check(CLI::Validator(
          [](std::string& text) {
            return !text.empty() && text[0] != '-'
                       ? std::string()
                       : "expected a number of frames >= 0, got " + text;
          },
          "FRAMES"));
  ScenarioOverrides view_overrides;
  AddScenarioOverrides(view, &view_overrides);

  PaperOptions paper_options;
  bool paper_no_video = false, paper_no_sweeps = false;
  auto* paper = app.add_subcommand("paper", "Run the paper's experiments and write a report");
  paper->add_option("--out", out_dir, "Output folder")->required();
  paper->add_flag("--no-video", paper_no_video, "Skip the videos and key-frame strips");
  paper->add_flag("--no-sweeps", paper_no_sweeps, "Skip the force sweeps");

  std::string plot_dir;
  auto* plot = app.add_subcommand("plot", "Figures from a run folder (gnuplot)");
  plot->add_option("dir", plot_dir, "Run folder")->required();

  SweepOptions sweep_options;
  sweep_options.workers = std::max(1u, std::thread::hardware_concurrency());
  auto* sweep = app.add_subcommand(
      "sweep", "Pushes over headings, forces, start times, durations: the recovery envelope");
  auto* one_heading = sweep->add_option("--heading", sweep_options.heading, "Heading (deg), one");
  sweep
      ->add_option("--headings", sweep_options.headings,
                   "Headings (deg): FROM:TO:STEP or A,B,... (e.g. 0:345:15)")
      ->check(kNonEmptyList)
      ->excludes(one_heading);
  auto* one_duration =
      sweep->add_option("--duration", sweep_options.duration, "Push duration (s), one");
  sweep->add_option("--durations", sweep_options.durations, "Push durations (s): list")
      ->check(kNonEmptyList)
      ->excludes(one_duration);
  sweep->add_option("--forces", sweep_options.forces, "FROM:TO:STEP in N (default 40:200:10)");
  sweep->add_option("--times", sweep_options.times, "Push start times (s): list (default 1.0)");
  sweep->add_option("--sim-time", sweep_options.sim_time, "Simulated time per push (s, default 8)");
  bool sweep_no_stepping = false;
  auto* in_place = sweep->add_flag("--no-stepping", sweep_no_stepping, "Postural balance only");
  sweep->add_flag("--both", sweep_options.both, "Stepping and postural balance alone")
      ->excludes(in_place);
  sweep->add_option("--workers", sweep_options.workers,
                    "Pushes run at once (default: the cores); the results do not depend on it");
  sweep->add_option("--robot", sweep_options.robot, "Robot description YAML");
  sweep->add_option("--controller", sweep_options.controller, "Controller gains YAML");
  sweep->add_option("--set", sweep_options.set,
                    "A gain for every push, KEY=VALUE (e.g. stepping.leg_use=1.0); repeatable");
  sweep->add_flag("--ray", sweep_options.ray,
                  "The pushes as tasks on a Ray cluster (RAY_ADDRESS, else a local one), from "
                  "the mstep command pip installs; the same results");
  sweep->add_option("--out", out_dir, "Output folder")->required();

  TuneSpec tune_spec;
  tune_spec.workers = sweep_options.workers;
  std::string tune_candidates, tune_speeds, tune_times;
  auto* tune = app.add_subcommand(
      "tune", "Choose a robot's own gains on tuning pushes and judge them on held-out ones");
  tune->add_option("--robot", tune_spec.robot, "Robot description YAML")->required();
  tune->add_option("--controller", tune_spec.controller, "Controller gains YAML");
  std::string candidate_names;
  for (const GainCandidate& c : RobotGainCandidates())
    candidate_names += (candidate_names.empty() ? "" : ", ") + c.name;
  tune->add_option("--candidates", tune_candidates,
                   "Candidates tried, A,B,... (default: all: " + candidate_names + ")");
  tune->add_option(
      "--speeds", tune_speeds,
      "Tuning pushes' Δv = F·T/m (m/s), FROM:TO:STEP or A,B,... (default 0.2:2.0:0.2; "
      "held out: half the first, halfway between, half a step beyond the last; of one speed, "
      "1.25 times it)");
  tune->add_option("--times", tune_times,
                   "Tuning pushes' start times (s) (default 1.0,1.17; held out 1.08,1.22)");
  tune->add_option(
      "--min-gain", tune_spec.min_gain,
      "A candidate is kept if it adds this fraction of the tuning pushes (default 0.02)");
  tune->add_option("--workers", tune_spec.workers,
                   "Pushes run at once (default: the cores); the results do not depend on it");
  bool tune_ray = false;
  tune->add_flag("--ray", tune_ray,
                 "Each sweep's pushes as tasks on a Ray cluster, as mstep sweep --ray; the same "
                 "choice");
  tune->add_option("--out", out_dir, "Output folder: tune.md, gains.yaml, trials.csv, tune.png")
      ->required();

  BenchOptions bench_options;
  std::string check_robot;
  auto* check = app.add_subcommand("check", "Load a robot description and print what mstep found");
  check->add_option("robot", check_robot, "Robot description YAML (default: the humanoid)");

  std::string stand_robot, stand_out;
  double knee_bend = 0;
  bool stand_yaml = false;
  auto* stand_pose = app.add_subcommand(
      "stand-pose", "A standing pose for a robot: soles flat, CoM over them, knees bent");
  stand_pose->add_option("robot", stand_robot, "Robot description YAML")->required();
  stand_pose->add_option("--knee-bend", knee_bend, "Knee bend (rad; default: the description's)");
  stand_pose->add_flag("--yaml", stand_yaml, "Print the YAML a description's stand_pose names");
  stand_pose->add_option("--out", stand_out,
                         "Write it to FILE: .xml an MJCF <keyframe>, otherwise YAML");

  auto* bench = app.add_subcommand("bench", "Time the controller tick against mj_step");
  bench->add_flag("--json", bench_options.json, "Print JSON");
  bench->add_option("--samples", bench_options.samples, "States timed");
  bench->add_option("--delta-v", bench_options.delta_v,
                    "The forward push the states are recorded under, as F T / m (m/s, default "
                    "0.75)");
  bench->add_option("--robot", bench_options.robot, "Robot description YAML");
  bench->add_option("--controller", bench_options.controller, "Controller gains YAML");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "mstep: error: {}\n", ParseErrorLine(app, e, argc, argv));
    return 2;
  }

  try {
    if (*run) {
      Scenario s = LoadScenario(scenario_path, false);
      ApplyScenarioOverrides(run_overrides, "run", &s);
      return parse_only ? 0 : RunScenario(s, out_dir);
    }
    if (*push) {
      for (auto [name, v] : {std::pair{"--force", force},
                             {"--duration", duration},
                             {"--heading", heading},
                             {"--time", push_time},
                             {"--sim-time", sim_time}})
        Require(std::isfinite(v), std::string("push: ") + name + ": expected a finite number");
      Require(force >= 0, "push: --force: expected a number >= 0");
      Require(duration >= 0, "push: --duration: expected a number >= 0");
      Require(push_time >= 0, "push: --time: expected a number >= 0");
      Require(sim_time > 0, "push: --sim-time: expected a number > 0");
      Require(sim_time <= kMaxSimTime,
              fmt::format("push: --sim-time: expected at most {:g} s, got {:g}", kMaxSimTime,
                          sim_time));
      Require(push_time < sim_time, fmt::format("push: --time: expected a time before --sim-time "
                                                "({:g} s): the push would never happen",
                                                sim_time));
      Scenario s;
      s.robot = robot.empty() ? DefaultRobotPath() : robot;
      s.controller = controller.empty() ? DefaultControllerPath() : controller;
      CheckFile(s.robot, "push: --robot");
      CheckFile(s.controller, "push: --controller");
      // Absolute, so the scenario.yaml the run writes runs again from anywhere.
      s.robot = fs::absolute(s.robot).lexically_normal().string();
      s.controller = fs::absolute(s.controller).lexically_normal().string();
      s.sim_time = sim_time;
      s.pushes.push_back(Push{push_time, duration, force, heading, body, Eigen::Vector3d::Zero()});
      s.options.stepping = !no_stepping;
      s.options.collision_avoidance = !no_avoidance;
      if (!priority.empty()) ParsePriority(priority, "push: --priority");
      s.options.priority = priority;
      s.gains = ParseGainSettings(push_set, "push: --set");
      s.source = "push";
      try {
        return parse_only ? 0 : RunScenario(s, out_dir);
      } catch (const Error& e) {  // named as the option, not the scenario push builds
        const std::string text = e.what(), key = "push: pushes[0].body:";
        if (text.compare(0, key.size(), key) == 0)
          throw Error("push: --body:" + text.substr(key.size()));
        throw;
      }
    }
    if (*check) {
      const std::string path = check_robot.empty() ? DefaultRobotPath() : check_robot;
      CheckFile(path, "check");
      const RobotModel robot = LoadRobot(path);
      if (parse_only) return 0;
      fmt::print("{}", CheckReport(robot));
      return 0;
    }
    if (*stand_pose) {
      CheckFile(stand_robot, "stand-pose");
      std::string extension = fs::path(stand_out).extension().string();
      for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      const bool xml = extension == ".xml";
      Require(!(xml && stand_yaml),
              "stand-pose: --yaml: excludes an --out ending .xml (an MJCF <keyframe>)");
      const bool given = stand_pose->count("--knee-bend") > 0;
      Require(!given || (std::isfinite(knee_bend) && knee_bend >= 0),
              "stand-pose: --knee-bend: expected a finite number >= 0");
      const RobotModel robot = LoadRobot(stand_robot);
      const double bend = given ? knee_bend : robot.knee_bend;
      const Eigen::VectorXd qpos = ComputeStandingPose(robot, bend, robot.default_qpos);
      if (parse_only) return 0;
      const std::string text =
          StandPoseText(robot, qpos, bend, !xml && (stand_yaml || !stand_out.empty()));
      if (stand_out.empty()) {
        fmt::print("{}", text);
        return 0;
      }
      std::ofstream out(stand_out);
      Require(static_cast<bool>(out << text), "stand-pose: --out: cannot write " + stand_out);
      fmt::print("{}: standing pose of {} ({})\n", stand_out, stand_robot,
                 xml ? "an MJCF <keyframe>" : "YAML for the description's stand_pose");
      return 0;
    }
    if (parse_only) return 0;  // what follows runs, plots, renders or opens windows
    if (*bench) return RunBench(bench_options);
    if (*plot) return PlotRun(plot_dir);
    if (*paper) {
      paper_options.video = !paper_no_video;
      paper_options.sweeps = !paper_no_sweeps;
      return RunPaper(out_dir, paper_options);
    }
    if (*view) {
      Scenario s;
      if (view_scenario.empty()) {
        s.robot = DefaultRobotPath();
        s.controller = DefaultControllerPath();
        s.source = "view";
      } else {
        s = LoadScenario(view_scenario, false);
      }
      ApplyScenarioOverrides(view_overrides, "view", &s);
      s.sim_time = 1e9;
      return RunViewer(s, view_frames);
    }
    if (*sweep) {
      sweep_options.stepping = !sweep_no_stepping;
      for (auto [flag, path] :
           {std::pair{"--robot", sweep_options.robot}, {"--controller", sweep_options.controller}})
        if (!path.empty()) CheckFile(path, std::string("sweep: ") + flag);
      Sweep(sweep_options, out_dir);
      return 0;
    }
    if (*tune) {
      CheckFile(tune_spec.robot, "tune: --robot");
      if (!tune_spec.controller.empty()) CheckFile(tune_spec.controller, "tune: --controller");
      if (!tune_candidates.empty()) {
        tune_spec.candidates.clear();
        std::stringstream list(tune_candidates);
        for (std::string name; std::getline(list, name, ',');) tune_spec.candidates.push_back(name);
      }
      if (!tune_speeds.empty()) tune_spec.speeds = ParseNumberList(tune_speeds, "tune: --speeds");
      if (!tune_times.empty()) tune_spec.start_times = ParseNumberList(tune_times, "tune: --times");
      const EnvelopeRunner ray = tune_ray ? RaySweepRunnerFor("tune: --ray") : EnvelopeRunner{};
      MakeFolder(out_dir);
      const TuneResult result = Tune(
          tune_spec,
          [](const std::string& line) {
            fmt::print("{}\n", line);
            std::fflush(stdout);
          },
          ray);
      WriteTuneFiles(result, out_dir);
      Gnuplot("tune", out_dir);
      fmt::print("{}", TunedGainsYaml(result));
      if (!HoldsOut(result))
        fmt::print("the choice does not hold out: it fits the tuning pushes, not the robot\n");
      fmt::print("report in {}/tune.md, gains in {}/gains.yaml\n", out_dir, out_dir);
      return 0;
    }
    if (*render) {
      Scenario s = LoadScenario(render_scenario, false);
      ApplyScenarioOverrides(render_overrides, "render", &s);
      const int frames = RenderScenario(s, out_dir, render_options);
      fmt::print("{}: {} frames in video.mp4, key frames and strip.png\n", out_dir, frames);
      return 0;
    }
  } catch (const Error& e) {
    fmt::print(stderr, "mstep: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {  // not foreseen: still one line, never an abort
    fmt::print(stderr, "mstep: error: {}\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace mstep

// mstep: reactive stepping of a pushed humanoid, from the command line.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "bench.h"
#include "mstep/config.h"
#include "mstep/simulation.h"
#include "mstep/viewer.h"
#include "render_command.h"

namespace fs = std::filesystem;
using namespace mstep;

namespace {

// Runs a scenario and writes DIR/{summary.json, log.csv, scenario.yaml, controller.yaml}.
int RunScenario(const Scenario& scenario, const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error(out_dir + ": cannot create the output folder: " + ec.message());
  Simulation sim(scenario);
  {
    std::ofstream(out_dir + "/scenario.yaml") << ToYaml(sim.scenario());
    std::ofstream(out_dir + "/controller.yaml")
        << ToYaml(LoadControllerConfig(scenario.controller));
  }
  sim.OpenLog(out_dir + "/log.csv");
  const RunSummary s = sim.Run();
  sim.CloseLog();
  WriteRunOutputs(s, sim.robot(), out_dir);
  fmt::print("{}: {} after {:.2f} s simulated, {} step(s), max CoM speed {:.2f} m/s\n", out_dir,
             s.fell ? fmt::format("fell at {:.2f} s ({})", s.fall_time, s.fall_reason)
                    : (s.recovered ? "recovered" : "standing, not yet at rest"),
             s.sim_time, s.steps.size(), s.max_com_speed);
  for (const StepRecord& st : s.steps)
    fmt::print("  step {:5s} lift {:.3f} s  land {:.3f} s  length {:.3f} m\n", SideName(st.foot),
               st.lift_time, st.land_time, st.length);
  fmt::print("results in {}/summary.json and {}/log.csv\n", out_dir, out_dir);
  return 0;
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw Error(what);
}

// Runs gnuplot on one of plots/*.gp for the folder, as PNG and SVG.
void Gnuplot(const std::string& script, const std::string& dir) {
  const std::string path = DataDir() + "/plots/" + script + ".gp";
  Require(fs::exists(path), "plot: " + path + ": file not found");
  for (const char* ext : {"png", "svg"}) {
    const std::string cmd =
        fmt::format("gnuplot -e \"dir='{}'; ext='{}'\" '{}' 2>&1", dir, ext, path);
    std::FILE* p = popen(cmd.c_str(), "r");
    Require(p != nullptr, "plot: cannot run gnuplot");
    std::string output;
    char buf[512];
    while (std::fgets(buf, sizeof(buf), p)) output += buf;
    const int status = pclose(p);
    Require(status == 0, fmt::format("plot: gnuplot failed on {} for {}: {}", script, dir,
                                     output.substr(0, output.find('\n'))));
  }
}

// mstep plot DIR: the figures of a run folder.
int PlotRun(const std::string& dir) {
  for (const char* f : {"log.csv", "steps.csv"})
    Require(fs::exists(dir + "/" + f),
            "plot: " + dir + "/" + f + ": file not found (run mstep run or push first)");
  Gnuplot("fig12", dir);
  Gnuplot("cop", dir);
  fmt::print(
      "{}: fig12.png/svg (CoM from the top, swing foot), cop.png/svg (CoP, indicators, momentum)\n",
      dir);
  return 0;
}

struct SweepOptions {
  double heading = 0, duration = 0.5, sim_time = 5.0;
  std::string forces = "40:200:10";
  bool stepping = true;
};

// mstep sweep: one push a force, survival and the first step's length.
int Sweep(const SweepOptions& o, const std::string& dir) {
  double lo = 0, hi = 0, step = 0;
  Require(std::sscanf(o.forces.c_str(), "%lf:%lf:%lf", &lo, &hi, &step) == 3 && step > 0 &&
              lo >= 0 && hi >= lo && std::isfinite(hi),
          "sweep: --forces: expected FROM:TO:STEP with 0 <= FROM <= TO and STEP > 0, got '" +
              o.forces + "'");
  Require(o.duration >= 0 && std::isfinite(o.duration),
          "sweep: --duration: expected a number >= 0");
  std::error_code ec;
  fs::create_directories(dir, ec);
  Require(!ec, dir + ": cannot create the output folder");
  std::ofstream csv(dir + "/sweep.csv");
  csv << "force,heading_deg,duration,fell,recovered,steps,first_step_length,max_com_speed\n";
  double best = -1;
  bool streak = true;
  for (double f = lo; f <= hi + 1e-9; f += step) {
    Scenario s;
    s.robot = DefaultRobotPath();
    s.controller = DefaultControllerPath();
    s.sim_time = o.sim_time;
    s.pushes.push_back(Push{1.0, o.duration, f, o.heading, "", Eigen::Vector3d::Zero()});
    s.options.stepping = o.stepping;
    Simulation sim(s);
    const RunSummary r = sim.Run();
    const double first = r.steps.empty() ? 0.0 : r.steps[0].length;
    csv << fmt::format("{},{},{},{:d},{:d},{},{:.4f},{:.4f}\n", f, o.heading, o.duration, r.fell,
                       r.recovered, r.steps.size(), first, r.max_com_speed);
    fmt::print("{:6.1f} N  {:9s}  {} step(s)  first {:.3f} m\n", f,
               r.fell        ? "fell"
               : r.recovered ? "recovered"
                             : "standing",
               r.steps.size(), first);
    streak = streak && r.recovered;
    if (streak) best = f;
  }
  csv.close();
  Gnuplot("sweep", dir);
  fmt::print("largest force recovered from {} N up without a failure: {}\n", lo,
             best >= 0 ? fmt::format("{} N", best) : "none");
  fmt::print("results in {}/sweep.csv and {}/sweep.png\n", dir, dir);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mstep: trajectory-free reactive stepping of a humanoid (Choi et al.)"};
  app.require_subcommand(1);

  std::string scenario_path, out_dir;
  auto* run = app.add_subcommand("run", "Run a scenario file");
  run->add_option("scenario", scenario_path, "Scenario YAML")->required();
  run->add_option("--out", out_dir, "Output folder")->required();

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
  push->add_option("--out", out_dir, "Output folder")->required();

  std::string render_scenario;
  RenderOptions render_options;
  auto* render = app.add_subcommand("render", "Render a scenario to MP4, key frames and a strip");
  render->add_option("scenario", render_scenario, "Scenario YAML")->required();
  render->add_option("--out", out_dir, "Output folder")->required();
  render->add_option("--fps", render_options.fps, "Frames per second")->check(CLI::Range(1, 240));
  render->add_option("--width", render_options.width, "Frame width")->check(CLI::Range(64, 1280));
  render->add_option("--height", render_options.height, "Frame height")->check(CLI::Range(64, 720));
  render->add_option("--keyframes", render_options.keyframes, "Key frames in the strip")
      ->check(CLI::Range(1, 20));

  std::string view_scenario;
  int view_frames = 0;
  auto* view = app.add_subcommand("view", "Watch a scenario live and push the robot");
  view->add_option("scenario", view_scenario, "Scenario YAML (default: standing, no push)");
  view->add_option("--frames", view_frames, "Close after this many frames (0: when closed)");

  std::string plot_dir;
  auto* plot = app.add_subcommand("plot", "Figures from a run folder (gnuplot)");
  plot->add_option("dir", plot_dir, "Run folder")->required();

  SweepOptions sweep_options;
  auto* sweep =
      app.add_subcommand("sweep", "Push with a range of forces; survival and step length");
  sweep->add_option("--heading", sweep_options.heading, "Heading (deg)");
  sweep->add_option("--duration", sweep_options.duration, "Push duration (s)");
  sweep->add_option("--forces", sweep_options.forces, "FROM:TO:STEP in N (default 40:200:10)");
  sweep->add_option("--sim-time", sweep_options.sim_time, "Simulated time per push (s)");
  bool sweep_no_stepping = false;
  sweep->add_flag("--no-stepping", sweep_no_stepping, "Postural balance only");
  sweep->add_option("--out", out_dir, "Output folder")->required();

  BenchOptions bench_options;
  auto* bench = app.add_subcommand("bench", "Time the controller tick against mj_step");
  bench->add_flag("--json", bench_options.json, "Print JSON");
  bench->add_option("--samples", bench_options.samples, "States timed");
  bench->add_option("--robot", bench_options.robot, "Robot description YAML");
  bench->add_option("--controller", bench_options.controller, "Controller gains YAML");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "mstep: error: {}\n", e.what());
    return 2;
  }

  try {
    if (*run) return RunScenario(LoadScenario(scenario_path), out_dir);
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
      Scenario s;
      s.robot = robot.empty() ? DefaultRobotPath() : robot;
      s.controller = controller.empty() ? DefaultControllerPath() : controller;
      Require(fs::exists(s.robot), "push: --robot: file not found: " + s.robot);
      Require(fs::exists(s.controller), "push: --controller: file not found: " + s.controller);
      s.sim_time = sim_time;
      s.pushes.push_back(Push{push_time, duration, force, heading, body, Eigen::Vector3d::Zero()});
      s.options.stepping = !no_stepping;
      s.options.collision_avoidance = !no_avoidance;
      if (!priority.empty()) ParsePriority(priority, "push: --priority");
      s.options.priority = priority;
      return RunScenario(s, out_dir);
    }
    if (*bench) return RunBench(bench_options);
    if (*plot) return PlotRun(plot_dir);
    if (*view) {
      Scenario s;
      if (view_scenario.empty()) {
        s.robot = DefaultRobotPath();
        s.controller = DefaultControllerPath();
      } else {
        s = LoadScenario(view_scenario);
      }
      s.sim_time = 1e9;
      return RunViewer(s, view_frames);
    }
    if (*sweep) {
      sweep_options.stepping = !sweep_no_stepping;
      return Sweep(sweep_options, out_dir);
    }
    if (*render) {
      const Scenario s = LoadScenario(render_scenario);
      std::error_code ec;
      fs::create_directories(out_dir, ec);
      if (ec) throw Error(out_dir + ": cannot create the output folder: " + ec.message());
      const int frames = RenderScenario(s, out_dir, render_options);
      fmt::print("{}: {} frames in video.mp4, key frames and strip.png\n", out_dir, frames);
      return 0;
    }
  } catch (const Error& e) {
    fmt::print(stderr, "mstep: error: {}\n", e.what());
    return 2;
  }
  return 0;
}

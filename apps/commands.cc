#include "commands.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "mstep/simulation.h"

namespace mstep {
namespace fs = std::filesystem;

// Runs a scenario and writes DIR/{summary.json, log.csv, scenario.yaml, controller.yaml}.
void MakeFolder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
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
  Gnuplot("lift_cop", dir);
  fmt::print(
      "{}: fig12 (CoM from the top, swing foot), cop (CoP, indicators, momentum), lift_cop "
      "(CoP at lift), as PNG and SVG\n",
      dir);
  return 0;
}

// mstep sweep: one push a force, survival and the first step's length.
double Sweep(const SweepOptions& o, const std::string& dir) {
  double lo = 0, hi = 0, step = 0;
  Require(std::sscanf(o.forces.c_str(), "%lf:%lf:%lf", &lo, &hi, &step) == 3 && step > 0 &&
              lo >= 0 && hi >= lo && std::isfinite(hi),
          "sweep: --forces: expected FROM:TO:STEP with 0 <= FROM <= TO and STEP > 0, got '" +
              o.forces + "'");
  Require(o.duration >= 0 && std::isfinite(o.duration),
          "sweep: --duration: expected a number >= 0");
  MakeFolder(dir);
  std::ofstream csv(dir + "/sweep.csv");
  csv << "force,heading_deg,duration,fell,recovered,steps,first_step_length,max_com_speed\n";
  double best = -1;
  bool streak = true;
  for (double f = lo; f <= hi + 1e-9; f += step) {
    Scenario s;
    s.robot = o.robot.empty() ? DefaultRobotPath() : o.robot;
    s.controller = o.controller.empty() ? DefaultControllerPath() : o.controller;
    s.sim_time = o.sim_time;
    s.pushes.push_back(Push{1.0, o.duration, f, o.heading, "", Eigen::Vector3d::Zero()});
    s.options.stepping = o.stepping;
    Simulation sim(s);
    const RunSummary r = sim.Run();
    const double first = r.steps.empty() ? 0.0 : r.steps[0].length;
    csv << fmt::format("{},{},{},{:d},{:d},{},{:.4f},{:.4f}\n", f, o.heading, o.duration, r.fell,
                       r.recovered, r.steps.size(), first, r.max_com_speed);
    if (!o.quiet)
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
  if (!o.quiet) {
    fmt::print("largest force recovered from {} N up without a failure: {}\n", lo,
               best >= 0 ? fmt::format("{} N", best) : "none");
    fmt::print("results in {}/sweep.csv and {}/sweep.png\n", dir, dir);
  }
  return best;
}

}  // namespace mstep

// The commands of the mstep program that write a run's outputs.
#pragma once

#include <string>

#include "mstep/config.h"
#include "mstep/envelope.h"
#include "mstep/simulation.h"

namespace mstep {

// The whole mstep command line: parses argv, runs the command, returns the
// exit code (2 for bad input, with a one-line message on stderr). With
// parse_only, it stops after the arguments (and the files they name for run
// and push) are checked, and runs nothing.
int CliMain(int argc, const char* const* argv, bool parse_only = false);

// mstep check: what mstep found in a robot description, as text.
std::string DescribeRobotModel(const RobotModel& robot);
// What `mstep check` prints: DescribeRobotModel, then the robot's own gains
// and the stepping lengths and times the gains file gives it.
std::string CheckReport(const RobotModel& robot);

// mstep stand-pose: a standing pose as an MJCF <keyframe> snippet, or (yaml)
// as the YAML file a description's stand_pose names.
std::string StandPoseText(const RobotModel& robot, const Eigen::VectorXd& qpos, double knee_bend,
                          bool yaml);

void MakeFolder(const std::string& dir);
void Require(bool ok, const std::string& what);

// --set KEY=VALUE options as (dotted key, YAML value) pairs, each checked as
// the gains file's keys are; errors name `what`.
std::vector<std::pair<std::string, std::string>> ParseGainSettings(
    const std::vector<std::string>& settings, const std::string& what);

// A scenario file's robot, gains file and gains, replaced from the command
// line (run, render, view): --robot, --controller, --set KEY=VALUE.
struct ScenarioOverrides {
  std::string robot, controller;
  std::vector<std::string> set;
};
// Sets them on `s` (loaded with LoadScenario(path, false)): the files given
// checked and made absolute, the scenario's own checked as its loader would,
// each --set in place of the scenario's gain of that key and applied last.
// Errors name `command` and the option, or the scenario file and its key.
void ApplyScenarioOverrides(const ScenarioOverrides& o, const std::string& command, Scenario* s);

// scenario.yaml and controller.yaml in DIR: exactly what the simulation runs.
void WriteScenarioFiles(const Simulation& sim, const std::string& out_dir);

// Runs a scenario into DIR: scenario.yaml, controller.yaml (what ran),
// log.csv, summary.json, steps.csv.
RunSummary RunToFolder(const Scenario& scenario, const std::string& out_dir);

// mstep run / push: RunToFolder and a report on the terminal.
int RunScenario(const Scenario& scenario, const std::string& out_dir);

// Runs gnuplot on plots/NAME.gp for a folder, as PNG and SVG.
// vars: more gnuplot variables, "a=1; b=2".
void Gnuplot(const std::string& script, const std::string& dir, const std::string& vars = "");

// The envelope plot's variables: which modes the sweep ran.
std::string EnvelopePlotVars(const EnvelopeSpec& spec, const std::vector<EnvelopeLimit>& limits);

// mstep plot DIR: fig12 and cop figures of a run folder.
int PlotRun(const std::string& dir);

struct SweepOptions {
  double heading = 0, duration = 0.5, sim_time = kEnvelopeSimTime;
  std::string headings;   // "FROM:TO:STEP" or "A,B,..." (deg); empty: heading
  std::string forces = "40:200:10";
  std::string times = "1.0";  // push start times (s)
  std::string durations;      // empty: duration
  std::string robot, controller;  // empty: the defaults
  std::vector<std::string> set;   // --set KEY=VALUE: gains over both
  bool stepping = true;
  bool both = false;  // stepping and postural balance alone
  int workers = 1;
  bool quiet = false;
  bool ray = false;  // the pushes on a Ray cluster, through the runner set below
};

// The runner of `mstep sweep --ray` and `mstep tune --ray` (a Ray cluster):
// the Python package's mstep command sets it while it runs; empty otherwise.
void SetRaySweepRunner(EnvelopeRunner runner);
// It, or an error naming `what` (the command's --ray) when none is set.
const EnvelopeRunner& RaySweepRunnerFor(const std::string& what);

// mstep sweep: runs.csv (every push) and envelope.csv (the limit per
// heading), envelope.png for several headings, sweep.csv and sweep.png (the
// first step against the force) for one. Returns the first heading's largest
// force recovered with every weaker one too (-1: none).
double Sweep(const SweepOptions& options, const std::string& dir);

}  // namespace mstep

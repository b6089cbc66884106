// A robot's own gains, chosen as the porting guide says: the switches the
// shipped robots take, each the cure of a symptom seen on some robot, are
// tried on a tuning set of pushes and kept while they add recoveries (greedy
// forward selection); the choice is then judged on pushes it never saw (other
// headings and start times, the other forces of the same speed grid).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "mstep/config.h"
#include "mstep/envelope.h"

namespace mstep {

// One switch a robot may need: a name, the symptom it mends and its gains
// (the gains file's dotted keys, YAML values). The value kSoleFriction stands
// for the robot's own: the least friction MuJoCo gives its soles on the floor
// (RobotModel::sole_friction, as `mstep check` prints it).
struct GainCandidate {
  std::string name;
  std::string symptom;
  std::vector<std::pair<std::string, std::string>> gains;
};

inline constexpr const char* kSoleFriction = "soles";

// The shipped robots' own gains (README, "Bring your own humanoid"), and
// the switches beyond the paper a robot may take as its own.
const std::vector<GainCandidate>& RobotGainCandidates();

// What decides whether a candidate applies to a robot: its soles, its knees
// and the gains it runs with (the gains file's with its own over them).
struct CandidateRobot {
  double sole_friction = -1.0;  // RobotModel::sole_friction (-1: unknown)
  bool has_knee = true;         // a knee found in either leg (RobotModel::knee_dofs)
  ControllerConfig own;
};

// The candidate's gains for the robot, the kSoleFriction value replaced by
// its soles' friction; "" in *not_for_robot when the candidate applies, else
// why not: the soles' friction unknown, zero or not below the plan's
// (contact.friction); the knees' bound where tasks.joint_limit_time bounds
// them already, or no knee was found; or the robot's own gains refuse the
// candidate's (the knees' bound without the momentum constraint).
GainCandidate CandidateForRobot(const GainCandidate& candidate, const CandidateRobot& robot,
                                std::string* not_for_robot);

// Forces (N, whole newtons, ascending, no repeats) whose pushes of `duration`
// give a robot of `mass` the speeds Δv = F·T/m in `speeds` (m/s).
std::vector<double> ForcesForSpeeds(double mass, double duration,
                                    const std::vector<double>& speeds);

// Held-out speeds for a tuning grid: half the first, halfway between each two,
// and half a step beyond the last (one speed: 1.25 times it).
std::vector<double> HeldOutSpeeds(const std::vector<double>& speeds);

// One set of candidates scored on the tuning pushes.
struct TuneTrial {
  std::vector<int> set;  // candidate indices, in the order chosen
  int recovered = 0;
};

// Greedy forward selection over n candidates. `recovered` scores a set; from
// the empty set, the candidate whose addition scores best is added while it
// adds at least min_gain; ties go to the earlier candidate. A candidate
// added whose set scores below 0 cannot be run with those chosen (the gains
// contradict each other: the knees' bound needs the momentum constraint that
// another candidate drops): it is neither chosen nor recorded. Every other
// set scored, the empty one first, is appended to trials. Returns the set
// chosen.
std::vector<int> SelectForward(int n, int min_gain,
                               const std::function<int(const std::vector<int>&)>& recovered,
                               std::vector<TuneTrial>* trials);

struct TuneSpec {
  std::string robot, controller;        // files; empty: the defaults
  std::vector<std::string> candidates;  // names of RobotGainCandidates(); empty: all
  // The tuning pushes: speeds (m/s) at headings and start times.
  std::vector<double> speeds{0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0};
  std::vector<double> headings_deg{0, 45, 90, 135, 180, 225, 270, 315};
  std::vector<double> start_times{1.0, 1.17};
  // The held-out pushes: between the tuning set's speeds, headings and times.
  std::vector<double> held_out_speeds;  // empty: HeldOutSpeeds(speeds), 0.1 to 2.1 by 0.2
  std::vector<double> held_out_headings_deg{22.5, 67.5, 112.5, 157.5, 202.5, 247.5, 292.5, 337.5};
  std::vector<double> held_out_start_times{1.08, 1.22};
  double duration = 0.5;   // s
  double min_gain = 0.02;  // a candidate must add this fraction of the tuning pushes (at least 1)
  double sim_time = kEnvelopeSimTime;
  int workers = 1;
};

struct TuneResult {
  std::vector<GainCandidate> candidates;  // those tried, in order
  std::vector<std::string> skipped;       // candidates the robot's gains already set
  std::vector<std::string> not_for_robot;  // "NAME: why", candidates that do not apply
  std::vector<int> chosen;                // indices into candidates
  std::vector<std::pair<std::string, std::string>> gains;      // of the chosen, in order
  std::vector<std::pair<std::string, std::string>> own_gains;  // the description's, before
  std::vector<TuneTrial> trials;
  EnvelopeSpec tuning, held_out;  // the robot's own gains only (before)
  std::vector<EnvelopeRun> tuning_before, tuning_after, held_out_before, held_out_after;
  double mass = 0;
  double min_gain = 0.02;  // as in the spec
};

// Whether the choice holds out: it adds at least min_gain of the held-out
// pushes (and at least one). No choice holds out trivially.
bool HoldsOut(const TuneResult& result);

// Checks the spec (bad input throws Error naming the option), then runs the
// selection and the held-out sets. progress, if given, gets one line a stage.
// runner, if given, runs each sweep in place of RunEnvelope (on a cluster).
TuneResult Tune(const TuneSpec& spec, const std::function<void(const std::string&)>& progress = {},
                const EnvelopeRunner& runner = {});

int RecoveredCount(const std::vector<EnvelopeRun>& runs);

// A Markdown report: the trials, the choice, before and after on both sets,
// the largest push recovered at each heading as F and Δv.
std::string TuneReport(const TuneResult& result);

// The choice as a robot description's `controller:` block: the robot's own
// gains with the chosen ones over them.
std::string TunedGainsYaml(const TuneResult& result);

// dir/tune.md (TuneReport), dir/gains.yaml (TunedGainsYaml), dir/trials.csv
// (each set scored) and the runs before and after: dir/tuning_{before,after}
// and dir/held_out_{before,after}, each a sweep's runs.csv and envelope.csv.
void WriteTuneFiles(const TuneResult& result, const std::string& dir);

}  // namespace mstep

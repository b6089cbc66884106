// Push-recovery envelopes: many pushes (headings x forces x start times x
// durations, with stepping and postural balance alone), run in parallel, and
// for each heading the largest force that is recovered with every weaker one.
// The results depend only on the inputs, never on the number of workers.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace mstep {

// Simulated time per push of a sweep (s). A push counts as recovered when the
// robot is at rest, upright and at its height by then; some recoveries take
// several steps and 3-4 s after the push, and at 5 s they still counted as
// not recovered.
inline constexpr double kEnvelopeSimTime = 8.0;

struct EnvelopeSpec {
  std::vector<double> headings_deg{0.0};
  std::vector<double> forces;  // N, ascending
  std::vector<double> start_times{1.0};
  std::vector<double> durations{0.5};
  std::vector<bool> stepping{true};  // stepping on, off, or both
  std::string robot, controller;     // files; empty: the defaults
  // Gains set on top of both (dotted keys, YAML values), as a scenario's `gains`.
  std::vector<std::pair<std::string, std::string>> gains;
  double sim_time = kEnvelopeSimTime;
  int workers = 1;
};

// One push of the envelope and how it ended.
struct EnvelopeRun {
  double heading_deg = 0, force = 0, start_time = 0, duration = 0;
  bool stepping = true;
  bool fell = false, recovered = false, timed_out = false;
  bool unstable = false;  // MuJoCo reset the simulation (counted as a fall)
  double fall_time = -1;
  int steps = 0, crossovers = 0, foot_collisions = 0;
  double first_step_length = 0;
  double max_com_speed = 0;
  double max_trunk_pitch = 0, max_trunk_roll = 0;  // rad, either way
  double max_trunk_tilt = 0;                       // rad from vertical, whichever way
  double min_com_height = 0;                       // m
  double standing_com_height = 0;                  // m, for the CoM drop
  double mass = 0;                                 // kg, the robot's, for Δv = F·T/m
};

// For a heading: the largest force recovered with every weaker force, at every
// start time and duration (-1: not even the weakest).
struct EnvelopeLimit {
  double heading_deg = 0;
  double stepping = -1, postural = -1;  // N; -1 also where that mode was not run
};

// Checks the spec (bad input throws Error) and runs every push, in a fixed
// order (heading, then force, start time, duration, stepping on before off).
// progress, if given, is called from the calling thread as runs finish.
std::vector<EnvelopeRun> RunEnvelope(const EnvelopeSpec& spec,
                                     const std::function<void(int done, int total)>& progress = {});

// How many pushes RunEnvelope runs: headings x forces x start times x
// durations x modes.
int EnvelopePushCount(const EnvelopeSpec& spec);

// The pushes [first, first + count) of RunEnvelope's order, each run as
// RunEnvelope runs it, so that parts run apart (on the machines of a cluster)
// and put together in order are RunEnvelope's runs, bit for bit. Checks the
// spec as RunEnvelope does; count 0 only checks it.
std::vector<EnvelopeRun> RunEnvelopePart(
    const EnvelopeSpec& spec, int first, int count,
    const std::function<void(int done, int total)>& progress = {});

// Runs a sweep's pushes somewhere other than this process's threads (the
// Python package runs them on a Ray cluster), returning RunEnvelope's runs;
// progress, if given, as RunEnvelope's, called on the calling thread.
using EnvelopeRunner = std::function<std::vector<EnvelopeRun>(
    const EnvelopeSpec&, const std::function<void(int done, int total)>& progress)>;

// MuJoCo's message as one line (its line breaks turned into spaces).
std::string MujocoMessageLine(const char* msg);

// A mju_user_warning handler: MuJoCo's warning as one line on stderr,
// "mstep: warning: MuJoCo (push at 0°, 300 N for 0.5 s from 0.5 s,
// stepping): ...", naming the push when RunEnvelope runs it on the calling
// thread.
void PrintMujocoWarning(const char* msg);

// PrintMujocoWarning's warnings on this thread held while one lives, and
// printed by Release(): a model load that then fails says why in its error
// alone, not after a warning of the same.
class HeldMujocoWarnings {
 public:
  HeldMujocoWarnings();
  ~HeldMujocoWarnings();  // drops what it holds
  HeldMujocoWarnings(const HeldMujocoWarnings&) = delete;
  HeldMujocoWarnings& operator=(const HeldMujocoWarnings&) = delete;
  void Release();

 private:
  std::vector<std::string> held_;
  std::vector<std::string>* before_;
};

std::vector<EnvelopeLimit> EnvelopeLimits(const EnvelopeSpec& spec,
                                          const std::vector<EnvelopeRun>& runs);

// "FROM:TO:STEP" or "A,B,C" as numbers; `what` names the option in errors.
std::vector<double> ParseNumberList(const std::string& text, const std::string& what);

// runs.csv and envelope.csv (one row a heading) in dir.
void WriteEnvelopeCsv(const std::vector<EnvelopeRun>& runs,
                      const std::vector<EnvelopeLimit>& limits, const std::string& dir);

// dir/controller.yaml: the gains every push of the sweep ran with (the gains
// file, the robot's own gains, then spec.gains).
void WriteEnvelopeConfig(const EnvelopeSpec& spec, const std::string& dir);

// The limits per heading as a Markdown table: each mode's force and, for a
// sweep of one duration T, its Δv = F·T/m; with both modes, stepping's limit
// over postural balance's; each mode's pushes recovered of those swept at the
// heading. Then a line: the limit forward (heading 0, if swept), the weakest
// heading, with both modes at how many headings stepping recovers twice
// postural balance's limit or more, and each mode's pushes recovered in all.
// limits.md.
std::string LimitsTable(const EnvelopeSpec& spec, const std::vector<EnvelopeRun>& runs,
                        const std::vector<EnvelopeLimit>& limits);
void WriteLimitsTable(const std::string& table, const std::string& dir);

// One line a script can parse: "envelope: key=value ...".
std::string EnvelopeSummaryLine(const std::vector<EnvelopeRun>& runs,
                                const std::vector<EnvelopeLimit>& limits);

}  // namespace mstep

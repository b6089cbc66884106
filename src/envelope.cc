#include "mstep/envelope.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

#include "mstep/config.h"
#include "mstep/simulation.h"

namespace mstep {
namespace fs = std::filesystem;

namespace {

// The push RunEnvelope is running on this thread ("" outside one), for
// PrintMujocoWarning: MuJoCo's warnings do not say which run they come from.
thread_local std::string current_run;

void Check(bool ok, const std::string& what) {
  if (!ok) throw Error(what);
}

bool AllFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

EnvelopeRun RunOne(const EnvelopeSpec& spec, const ControllerConfig& config, double heading,
                   double force, double start, double duration, bool stepping) {
  Scenario s;
  s.robot = spec.robot;
  s.controller = spec.controller;
  s.sim_time = spec.sim_time;
  s.pushes.push_back(Push{start, duration, force, heading, "", Eigen::Vector3d::Zero()});
  s.options.stepping = stepping;
  s.gains = spec.gains;
  Simulation sim(s, config);
  const RunSummary r = sim.Run();
  EnvelopeRun e;
  e.heading_deg = heading;
  e.force = force;
  e.start_time = start;
  e.duration = duration;
  e.stepping = stepping;
  e.fell = r.fell;
  e.recovered = r.recovered;
  e.timed_out = r.timed_out;
  e.unstable = r.unstable;
  e.fall_time = r.fall_time;
  e.steps = static_cast<int>(r.steps.size());
  e.crossovers = static_cast<int>(
      std::count_if(r.steps.begin(), r.steps.end(), [](const StepRecord& st) { return st.crossover; }));
  e.foot_collisions = r.foot_collisions;
  e.first_step_length = r.steps.empty() ? 0.0 : r.steps[0].length;
  e.max_com_speed = r.max_com_speed;
  e.max_trunk_pitch = r.max_trunk_pitch;
  e.max_trunk_roll = r.max_trunk_roll;
  e.max_trunk_tilt = r.max_trunk_tilt;
  e.min_com_height = r.min_com_height;
  e.standing_com_height = sim.robot().standing_com_height;
  e.mass = sim.robot().mass;
  return e;
}

}  // namespace

std::vector<double> ParseNumberList(const std::string& text, const std::string& what) {
  std::vector<double> out;
  double lo = 0, hi = 0, step = 0;
  char tail = 0;
  if (text.find(':') != std::string::npos) {
    const bool ok = std::sscanf(text.c_str(), "%lf:%lf:%lf%c", &lo, &hi, &step, &tail) == 3 &&
                    std::isfinite(lo) && std::isfinite(hi) && std::isfinite(step) && step > 0 &&
                    hi >= lo && (hi - lo) / step < 1e5;
    Check(ok, what + ": expected FROM:TO:STEP with FROM <= TO and STEP > 0, got '" + text + "'");
    const int n = static_cast<int>(std::floor((hi - lo) / step + 1e-9));
    for (int i = 0; i <= n; ++i) out.push_back(lo + i * step);
    return out;
  }
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    Check(used > 0 && used == item.size() && std::isfinite(v),
          what + ": expected numbers separated by commas, or FROM:TO:STEP, got '" + text + "'");
    out.push_back(v);
  }
  Check(!out.empty(), what + ": expected at least one number");
  return out;
}

int EnvelopePushCount(const EnvelopeSpec& spec) {
  const std::size_t n = spec.headings_deg.size() * spec.forces.size() * spec.start_times.size() *
                        spec.durations.size() * spec.stepping.size();
  Check(n <= 10000000, "sweep: expected at most 10000000 pushes, got " + std::to_string(n));
  return static_cast<int>(n);
}

std::vector<EnvelopeRun> RunEnvelope(const EnvelopeSpec& spec,
                                     const std::function<void(int, int)>& progress) {
  return RunEnvelopePart(spec, 0, EnvelopePushCount(spec), progress);
}

std::vector<EnvelopeRun> RunEnvelopePart(const EnvelopeSpec& spec_in, int first, int count,
                                         const std::function<void(int, int)>& progress) {
  EnvelopeSpec spec = spec_in;
  if (spec.robot.empty()) spec.robot = DefaultRobotPath();
  if (spec.controller.empty()) spec.controller = DefaultControllerPath();
  CheckFile(spec.robot, "sweep: --robot");
  CheckFile(spec.controller, "sweep: --controller");
  Check(!spec.headings_deg.empty() && AllFinite(spec.headings_deg),
        "sweep: --headings: expected finite numbers");
  Check(!spec.forces.empty() && AllFinite(spec.forces) &&
            std::is_sorted(spec.forces.begin(), spec.forces.end()) && spec.forces.front() >= 0,
        "sweep: --forces: expected ascending numbers >= 0");
  Check(!spec.start_times.empty() && AllFinite(spec.start_times) &&
            *std::min_element(spec.start_times.begin(), spec.start_times.end()) >= 0,
        "sweep: --times: expected numbers >= 0");
  Check(!spec.durations.empty() && AllFinite(spec.durations) &&
            *std::min_element(spec.durations.begin(), spec.durations.end()) >= 0,
        "sweep: --durations: expected numbers >= 0");
  Check(!spec.stepping.empty(), "sweep: no mode to run");
  // A value given twice would run its pushes twice; a heading is the same as
  // itself plus 360°. Sorted, the same values are neighbours.
  for (auto [option, values, turn] : {std::tuple{"--headings", &spec.headings_deg, 360.0},
                                      {"--forces", &spec.forces, 0.0},
                                      {"--times", &spec.start_times, 0.0},
                                      {"--durations", &spec.durations, 0.0}}) {
    std::vector<std::pair<double, double>> seen;  // (value as compared, as given)
    for (double v : *values) {
      const double turned = turn > 0 ? std::fmod(std::fmod(v, turn) + turn, turn) : v;
      seen.emplace_back(turned, v);
    }
    std::sort(seen.begin(), seen.end());
    for (std::size_t i = 1; i < seen.size(); ++i) {
      const auto [same, a] = seen[i];
      const double b = seen[i - 1].second;
      Check(same != seen[i - 1].first,
            fmt::format("sweep: {}: {:g} given twice{}", option, std::max(a, b),
                        a != b ? fmt::format(" (the same heading as {:g})", std::min(a, b)) : ""));
    }
  }
  Check(std::isfinite(spec.sim_time) && spec.sim_time > 0,
        "sweep: --sim-time: expected a number > 0");
  Check(spec.sim_time <= kMaxSimTime,
        fmt::format("sweep: --sim-time: expected at most {:g} s, got {:g}", kMaxSimTime,
                    spec.sim_time));
  Check(*std::max_element(spec.start_times.begin(), spec.start_times.end()) < spec.sim_time,
        fmt::format("sweep: --times: expected start times before --sim-time ({:g} s): a later "
                    "push would never happen",
                    spec.sim_time));
  Check(spec.workers >= 1 && spec.workers <= 256, "sweep: --workers: expected 1 to 256");
  const ControllerConfig config = LoadControllerConfig(spec.controller);
  WithOverrides(config, spec.gains, "sweep: gains");  // a bad key is reported here, once
  LoadRobot(spec.robot);  // a bad robot is reported here, once

  struct Job {
    double heading, force, start, duration;
    bool stepping;
  };
  std::vector<Job> jobs;
  for (double h : spec.headings_deg)
    for (double f : spec.forces)
      for (double t : spec.start_times)
        for (double d : spec.durations)
          for (bool st : spec.stepping) jobs.push_back({h, f, t, d, st});
  const int total = static_cast<int>(jobs.size());
  Check(first >= 0 && count >= 0 && first <= total && count <= total - first,
        fmt::format("sweep: part: expected pushes from 0 to {} of the sweep's {}, got {} from {}",
                    total, total, count, first));
  jobs = std::vector<Job>(jobs.begin() + first, jobs.begin() + first + count);

  std::vector<EnvelopeRun> runs(jobs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](bool report) {
    for (std::size_t i = next++; i < jobs.size() && !failed; i = next++) {
      try {
        const Job& j = jobs[i];
        current_run =
            fmt::format("push at {:g}°, {:g} N for {:g} s from {:g} s, {}", j.heading, j.force,
                        j.duration, j.start, j.stepping ? "stepping" : "postural");
        runs[i] = RunOne(spec, config, j.heading, j.force, j.start, j.duration, j.stepping);
        current_run.clear();
      } catch (...) {
        current_run.clear();
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
      ++done;
      if (report && progress) progress(done, static_cast<int>(jobs.size()));
    }
  };
  const int extra = std::min<int>(spec.workers, static_cast<int>(jobs.size())) - 1;
  std::vector<std::thread> threads;
  for (int w = 0; w < extra; ++w) threads.emplace_back(work, false);
  work(true);
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  if (progress) progress(static_cast<int>(jobs.size()), static_cast<int>(jobs.size()));
  return runs;
}

std::string MujocoMessageLine(const char* msg) {
  std::string text = msg ? msg : "";
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

namespace {
thread_local std::vector<std::string>* held_warnings = nullptr;
}  // namespace

HeldMujocoWarnings::HeldMujocoWarnings() : before_(held_warnings) { held_warnings = &held_; }

HeldMujocoWarnings::~HeldMujocoWarnings() { held_warnings = before_; }

void HeldMujocoWarnings::Release() {
  held_warnings = before_;
  for (const std::string& msg : held_) PrintMujocoWarning(msg.c_str());
  held_.clear();
}

void PrintMujocoWarning(const char* msg) {
  if (held_warnings) {
    held_warnings->push_back(msg ? msg : "");
    return;
  }
  if (current_run.empty())
    fmt::print(stderr, "mstep: warning: MuJoCo: {}\n", MujocoMessageLine(msg));
  else
    fmt::print(stderr, "mstep: warning: MuJoCo ({}): {}\n", current_run, MujocoMessageLine(msg));
}

std::vector<EnvelopeLimit> EnvelopeLimits(const EnvelopeSpec& spec,
                                          const std::vector<EnvelopeRun>& runs) {
  std::vector<EnvelopeLimit> limits;
  for (double h : spec.headings_deg) {
    EnvelopeLimit lim;
    lim.heading_deg = h;
    for (bool stepping : {true, false}) {
      if (std::find(spec.stepping.begin(), spec.stepping.end(), stepping) == spec.stepping.end())
        continue;
      double best = -1;
      for (double f : spec.forces) {
        bool all = true;
        for (const EnvelopeRun& r : runs)
          if (r.heading_deg == h && r.force == f && r.stepping == stepping) all = all && r.recovered;
        if (!all) break;
        best = f;
      }
      (stepping ? lim.stepping : lim.postural) = best;
    }
    limits.push_back(lim);
  }
  return limits;
}

void WriteEnvelopeConfig(const EnvelopeSpec& spec, const std::string& dir) {
  const std::string robot_path = spec.robot.empty() ? DefaultRobotPath() : spec.robot;
  const RobotModel robot = LoadRobot(robot_path);
  const ControllerConfig ran = WithOverrides(
      WithOverrides(
          LoadControllerConfig(spec.controller.empty() ? DefaultControllerPath() : spec.controller),
          robot.controller_overrides, robot_path + ": controller"),
      spec.gains, "sweep: gains");
  std::ofstream out(dir + "/controller.yaml");
  Check(static_cast<bool>(out << ToYaml(ran)), dir + "/controller.yaml: cannot write");
}

void WriteEnvelopeCsv(const std::vector<EnvelopeRun>& runs,
                      const std::vector<EnvelopeLimit>& limits, const std::string& dir) {
  std::ofstream csv(dir + "/runs.csv");
  Check(static_cast<bool>(csv), dir + "/runs.csv: cannot write");
  csv << "heading_deg,force,start_time,duration,stepping,fell,recovered,timed_out,fall_time,"
         "steps,crossovers,foot_collisions,first_step_length,max_com_speed,max_trunk_pitch,"
         "max_trunk_roll,max_trunk_tilt,min_com_height,com_drop,unstable\n";
  for (const EnvelopeRun& r : runs)
    csv << fmt::format(
        "{},{},{},{},{:d},{:d},{:d},{:d},{},{},{},{},"
        "{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:d}\n",
        r.heading_deg, r.force, r.start_time, r.duration, r.stepping, r.fell, r.recovered,
        r.timed_out, r.fell ? fmt::format("{:.4f}", r.fall_time) : "", r.steps, r.crossovers,
        r.foot_collisions, r.first_step_length, r.max_com_speed, r.max_trunk_pitch,
        r.max_trunk_roll, r.max_trunk_tilt, r.min_com_height,
        1.0 - r.min_com_height / r.standing_com_height, r.unstable);
  std::ofstream env(dir + "/envelope.csv");
  Check(static_cast<bool>(env), dir + "/envelope.csv: cannot write");
  env << "heading_deg,stepping,postural\n";
  auto text = [](double v) { return v >= 0 ? fmt::format("{}", v) : std::string(); };
  for (const EnvelopeLimit& l : limits)
    env << fmt::format("{},{},{}\n", l.heading_deg, text(l.stepping), text(l.postural));
}

std::string LimitsTable(const EnvelopeSpec& spec, const std::vector<EnvelopeRun>& runs,
                        const std::vector<EnvelopeLimit>& limits) {
  auto ran = [&](bool stepping) {
    return std::any_of(runs.begin(), runs.end(),
                       [&](const EnvelopeRun& r) { return r.stepping == stepping; });
  };
  const bool with = ran(true), without = ran(false);
  const double mass = runs.empty() ? 0.0 : runs.front().mass;
  // Δv is F·T/m for one push duration; over several, the limit holds for all.
  const bool dv = spec.durations.size() == 1 && mass > 0;
  const double per_newton = dv ? spec.durations.front() / mass : 0.0;
  // A limit at the largest force swept is a bound from below: ≥.
  const double top = spec.forces.empty() ? 0.0 : spec.forces.back();
  auto cell = [&](double f) {
    if (f < 0) return std::string("none");
    const char* at_least = f >= top ? "≥ " : "";
    return dv ? fmt::format("{}{:g} N ({:.2f} m/s)", at_least, f, f * per_newton)
              : fmt::format("{}{:g} N", at_least, f);
  };
  std::string head = "| heading |", rule = "|---|";
  if (with) head += " stepping |", rule += "---|";
  if (without) head += " postural balance alone |", rule += "---|";
  if (with && without) head += " stepping ÷ postural |", rule += "---|";
  // How many of each heading's pushes were recovered: where the limit is
  // only the edge, this shows how clean it is (holes above it, or none).
  if (with) head += " recovered, stepping |", rule += "---|";
  if (without) head += " recovered, postural |", rule += "---|";
  auto recovered = [&](double heading, bool stepping) {
    int n = 0, k = 0;
    for (const EnvelopeRun& r : runs)
      if (r.heading_deg == heading && r.stepping == stepping) ++n, k += r.recovered;
    return std::pair<int, int>{k, n};
  };
  std::array<std::pair<int, int>, 2> totals{};  // stepping, postural: recovered, swept
  std::string out = head + "\n" + rule + "\n";
  int doubled = 0;
  double weakest = 0, weakest_heading = 0, forward = -2;
  bool first = true;
  for (const EnvelopeLimit& l : limits) {
    const double primary = with ? l.stepping : l.postural;
    std::string row = fmt::format("| {:g}° |", l.heading_deg);
    if (with) row += " " + cell(l.stepping) + " |";
    if (without) row += " " + cell(l.postural) + " |";
    if (with && without) {
      // Postural balance recovering the largest force swept: no ratio to tell.
      const bool ratio = l.stepping >= 0 && l.postural > 0 && l.postural < top;
      row +=
          ratio ? fmt::format(" {}{:.2f} |", l.stepping >= top ? "≥ " : "", l.stepping / l.postural)
                : std::string(" – |");
      if (ratio && l.stepping >= 2 * l.postural) ++doubled;
    }
    for (bool stepping : {true, false}) {
      if (!(stepping ? with : without)) continue;
      const auto [k, n] = recovered(l.heading_deg, stepping);
      row += fmt::format(" {} of {} |", k, n);
      totals[stepping ? 0 : 1].first += k;
      totals[stepping ? 0 : 1].second += n;
    }
    out += row + "\n";
    if (first || primary < weakest) {  // "none" (-1) is the weakest of all
      first = false;
      weakest = primary;
      weakest_heading = l.heading_deg;
    }
    if (l.heading_deg == 0) forward = primary;
  }
  if (limits.empty()) return out;
  std::string line;
  if (forward > -2) line += fmt::format("Forward: {}. ", cell(forward));
  line += fmt::format("Weakest heading: {:g}°, {}.", weakest_heading, cell(weakest));
  if (with && without)
    line += fmt::format(
        " Stepping recovers twice postural balance's limit or more at {} of {} "
        "headings.",
        doubled, limits.size());
  line += " Recovered:";
  if (with) line += fmt::format(" stepping {} of {}", totals[0].first, totals[0].second);
  if (with && without) line += ",";
  if (without)
    line += fmt::format(" postural balance alone {} of {}", totals[1].first, totals[1].second);
  line += ".";
  // A simulation MuJoCo reset after a bad number counts as a fall; many of
  // them point at the model (motors far stronger than the robot's, say).
  const auto unstable =
      std::count_if(runs.begin(), runs.end(), [](const EnvelopeRun& r) { return r.unstable; });
  if (unstable > 0)
    line += fmt::format(
        " Unstable (MuJoCo reset the simulation after a bad number; counted as falls): {} of {} "
        "pushes (runs.csv: unstable).",
        unstable, runs.size());
  return out + "\n" + line + "\n";
}

void WriteLimitsTable(const std::string& table, const std::string& dir) {
  std::ofstream md(dir + "/limits.md");
  Check(static_cast<bool>(md), dir + "/limits.md: cannot write");
  md << table;
}

std::string EnvelopeSummaryLine(const std::vector<EnvelopeRun>& runs,
                                const std::vector<EnvelopeLimit>& limits) {
  std::string line = "envelope:";
  for (bool stepping : {true, false}) {
    std::vector<std::pair<double, double>> v;  // limit, heading
    for (const EnvelopeLimit& l : limits) {
      const double x = stepping ? l.stepping : l.postural;
      v.emplace_back(std::max(x, 0.0), l.heading_deg);
    }
    const bool ran = std::any_of(runs.begin(), runs.end(),
                                 [&](const EnvelopeRun& r) { return r.stepping == stepping; });
    if (!ran || v.empty()) continue;
    std::sort(v.begin(), v.end());
    const char* mode = stepping ? "stepping" : "postural";
    // The median of an even count is the mean of the two middle limits.
    const size_t mid = v.size() / 2;
    const double median = v.size() % 2 ? v[mid].first : 0.5 * (v[mid - 1].first + v[mid].first);
    line += fmt::format(" {0}_min_N={1} {0}_min_heading_deg={2} {0}_median_N={3} {0}_max_N={4}",
                        mode, v.front().first, v.front().second, median, v.back().first);
    int n = 0, ok = 0;
    double pitch = 0, roll = 0, tilt = 0, drop = 0;
    for (const EnvelopeRun& r : runs) {
      if (r.stepping != stepping) continue;
      ++n;
      if (!r.recovered) continue;
      ++ok;
      pitch = std::max(pitch, r.max_trunk_pitch);
      roll = std::max(roll, r.max_trunk_roll);
      tilt = std::max(tilt, r.max_trunk_tilt);
      drop = std::max(drop, 1.0 - r.min_com_height / r.standing_com_height);
    }
    line += fmt::format(
        " {0}_recovered={1} {0}_runs={2} {0}_worst_pitch_rad={3:.3f} {0}_worst_roll_rad={4:.3f} "
        "{0}_worst_tilt_rad={5:.3f} {0}_worst_com_drop={6:.3f}",
        mode, ok, n, pitch, roll, tilt, drop);
  }
  return line;
}

}  // namespace mstep

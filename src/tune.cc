#include "mstep/tune.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "mstep/config.h"
#include "mstep/robot.h"

namespace mstep {

namespace {

void Check(bool ok, const std::string& what) {
  if (!ok) throw Error(what);
}

// A gain of `fraction` of `pushes`, at least one push.
int MinGain(double fraction, std::size_t pushes) {
  return std::max(1, static_cast<int>(std::ceil(fraction * static_cast<double>(pushes))));
}

bool AscendingPositive(const std::vector<double>& v) {
  return !v.empty() && std::is_sorted(v.begin(), v.end()) &&
         std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x) && x > 0; });
}

bool FiniteNonNegative(const std::vector<double>& v) {
  return !v.empty() &&
         std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x) && x >= 0; });
}

std::string Names(const std::vector<GainCandidate>& candidates, const std::vector<int>& set) {
  std::string out;
  for (int i : set) out += (out.empty() ? "" : " + ") + candidates[i].name;
  return out.empty() ? "(the robot's own gains)" : "+ " + out;
}

// The largest push recovered at each heading, as "F N (Δv m/s)".
std::string LimitRow(const std::string& label, const EnvelopeSpec& spec,
                     const std::vector<EnvelopeRun>& runs, double mass) {
  std::string row = fmt::format("| {} | {} of {} |", label, RecoveredCount(runs), runs.size());
  for (const EnvelopeLimit& lim : EnvelopeLimits(spec, runs)) {
    if (lim.stepping < 0)
      row += " none |";
    else
      row +=
          fmt::format(" {:g} N ({:.2f}) |", lim.stepping, lim.stepping * spec.durations[0] / mass);
  }
  return row + "\n";
}

std::string LimitTable(const std::string& title, const EnvelopeSpec& spec,
                       const std::vector<EnvelopeRun>& before,
                       const std::vector<EnvelopeRun>& after, double mass) {
  std::string head = "| " + title + " | recovered |", rule = "|---|---|";
  for (double h : spec.headings_deg) {
    head += fmt::format(" {:g}° |", h);
    rule += "---|";
  }
  return head + "\n" + rule + "\n" + LimitRow("before", spec, before, mass) +
         LimitRow("after", spec, after, mass);
}

std::string SetDescription(const EnvelopeSpec& spec, double mass) {
  std::string headings, times;
  for (double h : spec.headings_deg)
    headings += fmt::format("{}{:g}°", headings.empty() ? "" : ", ", h);
  for (double t : spec.start_times) times += fmt::format("{}{:g} s", times.empty() ? "" : ", ", t);
  return fmt::format(
      "{} pushes of {:g} s at the trunk: headings {}; from {}; {:g} N to {:g} N (Δv {:.2f} to "
      "{:.2f} m/s)",
      spec.headings_deg.size() * spec.forces.size() * spec.start_times.size(), spec.durations[0],
      headings, times, spec.forces.front(), spec.forces.back(),
      spec.forces.front() * spec.durations[0] / mass,
      spec.forces.back() * spec.durations[0] / mass);
}

}  // namespace

const std::vector<GainCandidate>& RobotGainCandidates() {
  static const std::vector<GainCandidate> candidates = {
      {"landing_depth",
       "landings on a straight support leg hover a few cm up while the CoM falls off the support "
       "foot",
       {{"stepping.landing_depth", "0.094"}}},
      {"momentum_objective",
       "after a step the arms swing at their torque limits for seconds (legs of five joints)",
       {{"tasks.momentum_constraint", "false"}, {"tasks.momentum_weight", "300"}}},
      {"friction_compensation",
       "joints with MJCF frictionloss stay stuck and the trunk stays tilted at rest",
       {{"tasks.friction_velocity", "0.05"}}},
      {"straight_leg_height",
       "a step begins with the CoM asked so far down that the swing sole barely rises",
       {{"stepping.leg_use", "1.0"}}},
      {"loose_foot_steps",
       "after a step the rear sole hangs above the floor",
       {{"stepping.loose_foot_steps", "true"}}},
      {"lift_time_from_clearance",
       "a first step 1 cm long: the lift timed out with the sole a few mm up",
       {{"stepping.lift_time_from_clearance", "true"}}},
      {"crossover_hold",
       "a sideways step flips between a crossover and a step to its own side in mid-air",
       {{"stepping.crossover_hold", "true"}}},
      {"crossover_reach",
       "a sideways crossover follows its running target far across the support foot, and the "
       "next step cannot uncross the legs",
       {{"stepping.crossover_reach", "1.0"}}},
      {"lift_unloading",
       "a first step whose sole barely rises: the CoM asked down at once for the stride plans "
       "the support force down to half the weight",
       {{"stepping.lift_unloading", "0.1"}}},
      {"touchdown_depth",
       "a landing sole hovers a few mm above the floor for a tenth of a second or more while the "
       "CoM runs on",
       {{"stepping.touchdown_depth", "0.02"}}},
      {"knee_limit_time",
       "pushed, the knees run onto their straight stops and the trunk stays pitched at rest",
       {{"tasks.knee_limit_time", "0.02"}}},
      {"ankle_cop_limit",
       "on one foot the ankle motors saturate: the plan puts the CoP where they cannot hold it, "
       "and the robot tips about the sole's edge",
       {{"contact.ankle_cop_limit", "true"}}},
      {"sole_friction",
       "the soles slip: MuJoCo gives them less friction on the floor than the plan's "
       "contact.friction",
       {{"contact.friction", kSoleFriction}}},
  };
  return candidates;
}

GainCandidate CandidateForRobot(const GainCandidate& candidate, const CandidateRobot& robot,
                                std::string* not_for_robot) {
  GainCandidate out = candidate;
  std::string& why = *not_for_robot;
  why.clear();
  const double plan_friction = robot.own.contact.friction;
  for (auto& [key, value] : out.gains) {
    if (value != kSoleFriction) continue;
    if (robot.sole_friction < 0) {
      why = "the soles' friction on the floor is not known";
      continue;
    }
    if (robot.sole_friction >= plan_friction)
      why = fmt::format("the soles' friction on the floor ({}) is not below the plan's ({})",
                        robot.sole_friction, plan_friction);
    else if (robot.sole_friction == 0)
      why = "the soles have no friction on the floor";
    value = fmt::format("{}", robot.sole_friction);
  }
  // The knees' bound does nothing where every joint's is on, or no knee was found.
  if (why.empty() && candidate.name == "knee_limit_time") {
    if (robot.own.tasks.joint_limit_time > 0)
      why = "tasks.joint_limit_time bounds the knees already";
    else if (!robot.has_knee)
      why = "no knee was found in its legs";
  }
  if (why.empty()) {
    const std::string where = "candidate " + candidate.name;
    try {
      WithOverrides(robot.own, out.gains, where);
    } catch (const Error& e) {
      std::string what = e.what();
      if (what.rfind(where + ": ", 0) == 0) what.erase(0, where.size() + 2);
      why = "the robot's own gains refuse it (" + what + ")";
    }
  }
  return out;
}

std::vector<double> ForcesForSpeeds(double mass, double duration,
                                    const std::vector<double>& speeds) {
  std::vector<double> forces;
  for (double dv : speeds) {
    const double f = std::max(1.0, std::round(mass * dv / duration));
    if (forces.empty() || f > forces.back()) forces.push_back(f);
  }
  return forces;
}

std::vector<double> HeldOutSpeeds(const std::vector<double>& speeds) {
  if (speeds.size() == 1) return {1.25 * speeds[0]};
  std::vector<double> out{0.5 * speeds[0]};
  for (std::size_t i = 1; i < speeds.size(); ++i) out.push_back(0.5 * (speeds[i - 1] + speeds[i]));
  const std::size_t n = speeds.size();
  out.push_back(speeds[n - 1] + 0.5 * (speeds[n - 1] - speeds[n - 2]));
  return out;
}

int RecoveredCount(const std::vector<EnvelopeRun>& runs) {
  return static_cast<int>(
      std::count_if(runs.begin(), runs.end(), [](const EnvelopeRun& r) { return r.recovered; }));
}

std::vector<int> SelectForward(int n, int min_gain,
                               const std::function<int(const std::vector<int>&)>& recovered,
                               std::vector<TuneTrial>* trials) {
  std::vector<int> chosen;
  int best = recovered(chosen);
  trials->push_back({chosen, best});
  std::vector<bool> used(n, false);
  for (;;) {
    int pick = -1, pick_score = 0;
    for (int i = 0; i < n; ++i) {
      if (used[i]) continue;
      std::vector<int> set = chosen;
      set.push_back(i);
      const int score = recovered(set);
      if (score < 0) continue;  // cannot be run with those chosen
      trials->push_back({set, score});
      if (pick < 0 || score > pick_score) {
        pick = i;
        pick_score = score;
      }
    }
    if (pick < 0 || pick_score - best < min_gain) break;
    chosen.push_back(pick);
    used[pick] = true;
    best = pick_score;
  }
  return chosen;
}

TuneResult Tune(const TuneSpec& spec, const std::function<void(const std::string&)>& progress,
                const EnvelopeRunner& runner) {
  auto run = [&](const EnvelopeSpec& e) { return runner ? runner(e, {}) : RunEnvelope(e); };
  Check(AscendingPositive(spec.speeds), "tune: --speeds: expected ascending speeds > 0 (m/s)");
  const std::vector<double> held_out_speeds = spec.held_out_speeds.empty() && !spec.speeds.empty()
                                                  ? HeldOutSpeeds(spec.speeds)
                                                  : spec.held_out_speeds;
  Check(AscendingPositive(held_out_speeds),
        "tune: held-out speeds: expected ascending speeds > 0 (m/s)");
  Check(FiniteNonNegative(spec.start_times), "tune: --times: expected start times >= 0 (s)");
  Check(FiniteNonNegative(spec.held_out_start_times),
        "tune: held-out start times: expected start times >= 0 (s)");
  Check(!spec.headings_deg.empty() && !spec.held_out_headings_deg.empty(),
        "tune: headings: expected at least one");
  Check(std::isfinite(spec.duration) && spec.duration > 0, "tune: duration: expected a time > 0");
  Check(std::isfinite(spec.min_gain) && spec.min_gain >= 0 && spec.min_gain < 1,
        "tune: --min-gain: expected a fraction from 0 to below 1");

  TuneResult result;
  const std::string robot_path = spec.robot.empty() ? DefaultRobotPath() : spec.robot;
  const std::string controller_path =
      spec.controller.empty() ? DefaultControllerPath() : spec.controller;
  CheckFile(robot_path, "tune: --robot");
  CheckFile(controller_path, "tune: --controller");
  const RobotModel robot = LoadRobot(robot_path);
  result.mass = robot.mass;
  result.own_gains = robot.controller_overrides;
  result.min_gain = spec.min_gain;
  const ControllerConfig own =
      WithOverrides(LoadControllerConfig(controller_path), robot.controller_overrides,
                    robot_path + ": controller");
  const std::string own_yaml = ToYaml(own);

  // The candidates asked for, less those the robot's own gains already set.
  const CandidateRobot facts{robot.sole_friction,
                             robot.knee_dofs[0] >= 0 || robot.knee_dofs[1] >= 0, own};
  const std::vector<GainCandidate>& all = RobotGainCandidates();
  std::vector<std::string> names = spec.candidates;
  if (names.empty())
    for (const GainCandidate& c : all) names.push_back(c.name);
  for (const std::string& name : names) {
    auto it = std::find_if(all.begin(), all.end(),
                           [&](const GainCandidate& c) { return c.name == name; });
    if (it == all.end()) {
      std::string known;
      for (const GainCandidate& c : all) known += (known.empty() ? "" : ", ") + c.name;
      throw Error("tune: --candidates: unknown candidate '" + name + "' (expected " + known + ")");
    }
    std::string why;
    const GainCandidate c = CandidateForRobot(*it, facts, &why);
    if (!why.empty())
      result.not_for_robot.push_back(name + ": " + why);
    else if (ToYaml(WithOverrides(own, c.gains, "candidate " + name)) == own_yaml)
      result.skipped.push_back(name);
    else
      result.candidates.push_back(c);
  }

  auto make_spec = [&](const std::vector<double>& speeds, const std::vector<double>& headings,
                       const std::vector<double>& times) {
    EnvelopeSpec e;
    e.robot = robot_path;
    e.controller = controller_path;
    e.headings_deg = headings;
    e.forces = ForcesForSpeeds(robot.mass, spec.duration, speeds);
    e.start_times = times;
    e.durations = {spec.duration};
    e.stepping = {true};
    e.sim_time = spec.sim_time;
    e.workers = spec.workers;
    return e;
  };
  result.tuning = make_spec(spec.speeds, spec.headings_deg, spec.start_times);
  result.held_out =
      make_spec(held_out_speeds, spec.held_out_headings_deg, spec.held_out_start_times);
  auto with_gains = [&](EnvelopeSpec e, const std::vector<int>& set) {
    for (int i : set)
      for (const auto& g : result.candidates[i].gains) e.gains.push_back(g);
    return e;
  };

  std::map<std::vector<int>, std::vector<EnvelopeRun>> scored;
  auto recovered = [&](const std::vector<int>& set) {
    const EnvelopeSpec e = with_gains(result.tuning, set);
    try {
      WithOverrides(own, e.gains, "tune");
    } catch (const Error&) {
      return -1;  // gains that contradict each other
    }
    std::vector<EnvelopeRun> runs = run(e);
    const int n = RecoveredCount(runs);
    if (progress)
      progress(fmt::format("{}: {} of {}", Names(result.candidates, set), n, runs.size()));
    scored[set] = std::move(runs);
    return n;
  };
  const std::size_t pushes = result.tuning.headings_deg.size() * result.tuning.forces.size() *
                             result.tuning.start_times.size();
  const int min_gain = MinGain(spec.min_gain, pushes);
  result.chosen = SelectForward(static_cast<int>(result.candidates.size()), min_gain, recovered,
                                &result.trials);
  for (int i : result.chosen)
    for (const auto& g : result.candidates[i].gains) result.gains.push_back(g);
  result.tuning_before = scored[{}];
  result.tuning_after = scored[result.chosen];

  if (progress) progress("held out, the robot's own gains");
  result.held_out_before = run(result.held_out);
  if (result.chosen.empty()) {
    result.held_out_after = result.held_out_before;
  } else {
    if (progress) progress("held out, " + Names(result.candidates, result.chosen));
    result.held_out_after = run(with_gains(result.held_out, result.chosen));
  }
  return result;
}

bool HoldsOut(const TuneResult& r) {
  if (r.chosen.empty()) return true;
  return RecoveredCount(r.held_out_after) - RecoveredCount(r.held_out_before) >=
         MinGain(r.min_gain, r.held_out_before.size());
}

std::string TuneReport(const TuneResult& r) {
  const std::size_t pushes = r.tuning_before.size();
  std::string out = fmt::format("# Gains of its own for {} ({:.1f} kg)\n\n",
                                std::filesystem::path(r.tuning.robot).filename().string(), r.mass);
  out += "Tuning set: " + SetDescription(r.tuning, r.mass) + ".\n";
  out += "Held out: " + SetDescription(r.held_out, r.mass) + ".\n\n";
  if (!r.skipped.empty()) {
    std::string skipped;
    for (const std::string& s : r.skipped) skipped += (skipped.empty() ? "" : ", ") + s;
    out += "Already set by the robot's own gains, not tried: " + skipped + ".\n\n";
  }
  for (const std::string& s : r.not_for_robot) out += "Not tried on this robot: " + s + ".\n\n";
  out +=
      "Each round adds the candidate that recovers the most tuning pushes, while it adds\n"
      "at least the minimum gain.\n\n| candidates | recovered of " +
      std::to_string(pushes) + " |\n|---|---|\n";
  for (const TuneTrial& t : r.trials)
    out += fmt::format("| {} | {} |\n", Names(r.candidates, t.set), t.recovered);
  out += "\nChosen: " + (r.chosen.empty() ? std::string("none") : Names(r.candidates, r.chosen)) +
         ".\n\n";
  for (int i : r.chosen) {
    std::string gains;
    for (const auto& g : r.candidates[i].gains)
      gains += (gains.empty() ? "" : ", ") + g.first + ": " + g.second;
    out += fmt::format("- `{}` ({}): {}\n", r.candidates[i].name, gains, r.candidates[i].symptom);
  }
  if (!r.chosen.empty()) out += "\n";
  out +=
      "The largest force recovered with every weaker one, at every start time, and its Δv "
      "(m/s):\n\n";
  out += LimitTable("tuning set", r.tuning, r.tuning_before, r.tuning_after, r.mass) + "\n";
  out += LimitTable("held out", r.held_out, r.held_out_before, r.held_out_after, r.mass);
  if (!r.chosen.empty()) {
    const int gain = RecoveredCount(r.held_out_after) - RecoveredCount(r.held_out_before);
    out += HoldsOut(r)
               ? fmt::format("\nThe choice holds out: {:+d} of the held-out pushes.\n", gain)
               : fmt::format(
                     "\nThe choice does not hold out: {:+d} of the held-out pushes, under the "
                     "minimum gain of {}. It fits the tuning pushes, not the robot; keep the "
                     "robot's own gains, or look at the limits per heading above.\n",
                     gain, MinGain(r.min_gain, r.held_out_before.size()));
  }
  return out;
}

std::string TunedGainsYaml(const TuneResult& r) {
  std::vector<std::pair<std::string, std::string>> gains = r.own_gains;
  for (const auto& g : r.gains) {
    auto it = std::find_if(gains.begin(), gains.end(),
                           [&](const auto& own) { return own.first == g.first; });
    if (it != gains.end())
      it->second = g.second;
    else
      gains.push_back(g);
  }
  std::string out = fmt::format(
      "# The robot's own gains after mstep tune: {} of {} tuning pushes recovered against {}, {} "
      "of {} held out against {}{}.\n",
      RecoveredCount(r.tuning_after), r.tuning_after.size(), RecoveredCount(r.tuning_before),
      RecoveredCount(r.held_out_after), r.held_out_after.size(), RecoveredCount(r.held_out_before),
      HoldsOut(r) ? "" : " (the choice does not hold out)");
  if (gains.empty()) return out + "controller: {}\n";
  out += "controller:\n";
  for (const auto& g : gains) out += "  " + g.first + ": " + g.second + "\n";
  return out;
}

void WriteTuneFiles(const TuneResult& r, const std::string& dir) {
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream out(dir + "/" + name);
    Check(static_cast<bool>(out << text), dir + "/" + name + ": cannot write");
  };
  write("tune.md", TuneReport(r));
  write("gains.yaml", TunedGainsYaml(r));
  std::string csv = "set,recovered,pushes\n";
  for (const TuneTrial& t : r.trials) {
    std::string set;
    for (int i : t.set) set += (set.empty() ? "" : "+") + r.candidates[i].name;
    csv +=
        fmt::format("{},{},{}\n", set.empty() ? "own" : set, t.recovered, r.tuning_before.size());
  }
  write("trials.csv", csv);
  const std::pair<const char*, std::pair<const EnvelopeSpec*, const std::vector<EnvelopeRun>*>>
      sets[] = {{"tuning_before", {&r.tuning, &r.tuning_before}},
                {"tuning_after", {&r.tuning, &r.tuning_after}},
                {"held_out_before", {&r.held_out, &r.held_out_before}},
                {"held_out_after", {&r.held_out, &r.held_out_after}}};
  for (const auto& [name, set] : sets) {
    const std::string sub = dir + "/" + name;
    std::error_code ec;
    std::filesystem::create_directories(sub, ec);
    Check(!ec, sub + ": cannot create the folder: " + ec.message());
    WriteEnvelopeCsv(*set.second, EnvelopeLimits(*set.first, *set.second), sub);
  }
}

}  // namespace mstep

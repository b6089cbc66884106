#include "mstep/config.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "yaml_archive.h"

#ifndef MSTEP_DATA_DIR
#define MSTEP_DATA_DIR "."
#endif

namespace mstep {
namespace fs = std::filesystem;

// One Serialize per struct: the same walk loads (strictly) and saves.
template <class A>
void Serialize(A* a, MomentumGains* c) {
  a->Visit("gamma_lp", &c->gamma_lp, Bound::kNonNegative);
  a->Visit("gamma_ld", &c->gamma_ld, Bound::kNonNegative);
  a->Visit("gamma_kd", &c->gamma_kd, Bound::kNonNegative);
  a->Visit("upright_rate", &c->upright_rate, Bound::kNonNegative);
}

template <class A>
void Serialize(A* a, ContactConfig* c) {
  a->Visit("friction", &c->friction, Bound::kPositive);
  a->Visit("priority_weight", &c->priority_weight, Bound::kPositive);
  a->Visit("regularization", &c->regularization, Bound::kPositive);
  a->Visit("sole_margin", &c->sole_margin, Bound::kNonNegative);
  a->Visit("ankle_cop_limit", &c->ankle_cop_limit);
}

template <class A>
void Serialize(A* a, TaskConfig* c) {
  a->Visit("momentum_weight", &c->momentum_weight, Bound::kPositive);
  a->Visit("upper_body_weight", &c->upper_body_weight, Bound::kNonNegative);
  a->Visit("leg_twist_weight", &c->leg_twist_weight, Bound::kNonNegative);
  a->Visit("swing_foot_weight", &c->swing_foot_weight, Bound::kNonNegative);
  a->Visit("posture_weight", &c->posture_weight, Bound::kNonNegative);
  a->Visit("pelvis_weight", &c->pelvis_weight, Bound::kNonNegative);
  a->Visit("regularization", &c->regularization, Bound::kPositive);
  a->Visit("upper_body_kp", &c->upper_body_kp, Bound::kNonNegative);
  a->Visit("upper_body_kd", &c->upper_body_kd, Bound::kNonNegative);
  a->Visit("leg_twist_kp", &c->leg_twist_kp, Bound::kNonNegative);
  a->Visit("leg_twist_kd", &c->leg_twist_kd, Bound::kNonNegative);
  a->Visit("posture_kp", &c->posture_kp, Bound::kNonNegative);
  a->Visit("posture_kd", &c->posture_kd, Bound::kNonNegative);
  a->Visit("pelvis_kp", &c->pelvis_kp, Bound::kNonNegative);
  a->Visit("pelvis_kd", &c->pelvis_kd, Bound::kNonNegative);
  a->Visit("swing_kp", &c->swing_kp, Bound::kNonNegative);
  a->Visit("swing_kd", &c->swing_kd, Bound::kNonNegative);
  a->Visit("swing_rot_kp", &c->swing_rot_kp, Bound::kNonNegative);
  a->Visit("swing_rot_kd", &c->swing_rot_kd, Bound::kNonNegative);
  a->Visit("swing_max_acc", &c->swing_max_acc, Bound::kNonNegative);
  a->Visit("contact_kd", &c->contact_kd, Bound::kNonNegative);
  a->Visit("torque_limits", &c->torque_limits);
  a->Visit("joint_limit_time", &c->joint_limit_time, Bound::kNonNegative);
  a->Visit("knee_limit_time", &c->knee_limit_time, Bound::kNonNegative);
  a->Visit("friction_velocity", &c->friction_velocity, Bound::kNonNegative);
  a->Visit("toe_give", &c->toe_give, Bound::kPositive);
  a->Visit("momentum_constraint", &c->momentum_constraint);
}

template <class A>
void Serialize(A* a, IndicatorGains* c) {
  a->Visit("d_l", &c->d_l, Bound::kNonNegative);
  a->Visit("d_k", &c->d_k, Bound::kNonNegative);
}

template <class A>
void Serialize(A* a, SteppingConfig* c) {
  a->Visit("trigger", &c->trigger);
  a->Visit("lift", &c->lift);
  a->Visit("target", &c->target);
  a->Visit("target_indicator", &c->target_indicator);
  a->Visit("swing_timing", &c->swing_timing);
  a->Visit("step_time", &c->step_time, Bound::kPositive);
  a->Visit("swing_height", &c->swing_height, Bound::kNonNegative);
  a->Visit("lift_polygon_scale", &c->lift_polygon_scale, Bound::kUnit);
  a->Visit("lift_clearance", &c->lift_clearance, Bound::kNonNegative);
  a->Visit("alpha", &c->alpha, Bound::kNonNegative);
  a->Visit("lift_length_scale", &c->lift_length_scale, Bound::kPositive);
  a->Visit("landing_distance", &c->landing_distance, Bound::kPositive);
  a->Visit("max_lift_time", &c->max_lift_time, Bound::kPositive);
  a->Visit("lift_time_from_clearance", &c->lift_time_from_clearance);
  a->Visit("max_landing_time", &c->max_landing_time, Bound::kPositive);
  a->Visit("landing_depth", &c->landing_depth, Bound::kNonNegative);
  a->Visit("touchdown_depth", &c->touchdown_depth, Bound::kNonNegative);
  a->Visit("land_on_ground", &c->land_on_ground);
  a->Visit("leg_use", &c->leg_use, Bound::kUnit);
  a->Visit("lift_unloading", &c->lift_unloading, Bound::kUnit);
  a->Visit("l0", &c->l0, Bound::kNonNegative);
  a->Visit("ld", &c->ld, Bound::kNonNegative);
  a->Visit("swing_clearance", &c->swing_clearance, Bound::kNonNegative);
  a->Visit("max_step_length", &c->max_step_length, Bound::kPositive);
  a->Visit("min_step_width", &c->min_step_width, Bound::kNonNegative);
  a->Visit("crossover_depth", &c->crossover_depth, Bound::kNonNegative);
  a->Visit("crossover_hold", &c->crossover_hold);
  a->Visit("crossover_reach", &c->crossover_reach, Bound::kNonNegative);
  a->Visit("upright_leg_landing", &c->upright_leg_landing);
  a->Visit("crossover_swing_kp", &c->crossover_swing_kp, Bound::kNonNegative);
  a->Visit("crossover_swing_kd", &c->crossover_swing_kd, Bound::kNonNegative);
  a->Visit("crossover_behind", &c->crossover_behind);
  a->Visit("side_step", &c->side_step);
  a->Visit("trailing_foot", &c->trailing_foot);
  a->Visit("loose_foot_steps", &c->loose_foot_steps);
  a->Visit("loose_foot_time", &c->loose_foot_time, Bound::kNonNegative);
  a->Visit("settle_time", &c->settle_time, Bound::kNonNegative);
  a->Visit("recovery_time", &c->recovery_time, Bound::kNonNegative);
}

template <class A>
void Serialize(A* a, ControllerConfig* c) {
  a->Visit("momentum", &c->momentum);
  a->Visit("contact", &c->contact);
  a->Visit("tasks", &c->tasks);
  a->Visit("stepping", &c->stepping);
  a->Visit("balance_priority", &c->balance_priority);
  a->Visit("balance_priority_stepping", &c->balance_priority_stepping);
  a->Visit("stepping_priority", &c->stepping_priority);
  a->Visit("reference_com_height", &c->reference_com_height, Bound::kNonNegative);
}

template <class A>
void Serialize(A* a, Push* p) {
  a->Visit("time", &p->time, Bound::kNonNegative);
  a->Visit("duration", &p->duration, Bound::kNonNegative);
  a->Visit("force", &p->force, Bound::kNonNegative);
  a->Visit("heading_deg", &p->heading_deg);
  a->Visit("body", &p->body);
  a->Visit("point", &p->point);
}

template <class A>
void Serialize(A* a, Box* b) {
  a->Visit("time", &b->time, Bound::kNonNegative);
  a->Visit("mass", &b->mass, Bound::kPositive);
  a->Visit("size", &b->size, Bound::kPositive);
  a->Visit("speed", &b->speed, Bound::kNonNegative);
  a->Visit("heading_deg", &b->heading_deg);
  a->Visit("height", &b->height, Bound::kPositive);
}

template <class A>
void Serialize(A* a, ScenarioOptions* o) {
  a->Visit("stepping", &o->stepping);
  a->Visit("collision_avoidance", &o->collision_avoidance);
  a->Visit("priority", &o->priority);
  a->Visit("max_wall_time", &o->max_wall_time, Bound::kPositive);
}

template <class A>
void Serialize(A* a, Scenario* s) {
  a->Visit("robot", &s->robot);
  a->Visit("controller", &s->controller);
  a->Visit("sim_time", &s->sim_time, Bound::kPositive);
  a->Visit("pushes", &s->pushes);
  a->Visit("boxes", &s->boxes);
  a->Visit("options", &s->options);
}

namespace {
std::string& DataDirSetting() {
  static std::string dir = MSTEP_DATA_DIR;
  return dir;
}
}  // namespace

void SetDataDir(const std::string& dir) { DataDirSetting() = dir; }

std::string DataDir() {
  const char* env = std::getenv("MSTEP_DATA_DIR");
  return env && *env ? env : DataDirSetting();
}
std::size_t EditDistance(const std::string& a, const std::string& b) {
  // Optimal string alignment: three rows of the Levenshtein table, and a swap
  // of two neighbouring letters one edit.
  std::vector<std::size_t> before(b.size() + 1), last(b.size() + 1), row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) last[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      row[j] = std::min({last[j] + 1, row[j - 1] + 1, last[j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        row[j] = std::min(row[j], before[j - 2] + 1);
    }
    std::swap(before, last);
    std::swap(last, row);
  }
  return last[b.size()];
}

std::string NearestWord(const std::string& word, const std::vector<std::string>& words) {
  if (word.empty()) return "";
  for (const std::string& w : words)
    if (w.size() > word.size() && w.compare(0, word.size(), word) == 0) return w;
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(1, word.size() / 4) + 1;
  for (const std::string& w : words) {
    const std::size_t d = EditDistance(word, w);
    if (d < best_distance) {
      best_distance = d;
      best = w;
    }
  }
  return best;
}

std::string CannotOpen(const std::string& path) {
  std::string what = "cannot open file";
  std::error_code ec;
  const std::filesystem::path p(path);
  if (!path.empty() && p.is_relative() && !std::filesystem::exists(p, ec)) {
    const std::filesystem::path shipped = std::filesystem::path(DataDir()) / p;
    if (std::filesystem::is_regular_file(shipped, ec))
      what += " (relative to the current folder; mstep's own " + path + " is " +
              shipped.lexically_normal().string() + ")";
  }
  return what;
}

std::string DefaultRobotPath() { return DataDir() + "/models/humanoid56.yaml"; }
std::string DefaultControllerPath() { return DataDir() + "/config/paper.yaml"; }

void CheckFile(const std::string& path, const std::string& what) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec == std::errc::permission_denied) throw Error(what + ": permission denied: " + path);
  if (!fs::exists(status)) throw Error(what + ": file not found: " + path);
  if (fs::is_directory(status)) throw Error(what + ": expected a file, got a folder: " + path);
  if (!fs::is_regular_file(status))
    throw Error(what + ": expected a file, got a device or pipe: " + path);
}

Priority ParsePriority(const std::string& text, const std::string& where) {
  if (text == "linear") return Priority::kLinear;
  if (text == "angular") return Priority::kAngular;
  throw Error(where + ": expected linear or angular, got '" + text + "'");
}

const char* PriorityName(Priority p) { return p == Priority::kLinear ? "linear" : "angular"; }

const char* StepIndicatorName(StepIndicator i) {
  return i == StepIndicator::kDesiredCop ? "desired_cop" : "capture_point";
}

const char* SwingTimingName(SwingTiming t) {
  return t == SwingTiming::kReactive ? "reactive" : "timed";
}

ControllerConfig LoadControllerConfig(const std::string& path) {
  return LoadControllerConfig(path, {});
}

namespace {
// Replaces dotted keys of `root` by YAML values, making the mappings it
// leaves out; errors name `path`.
void ApplyOverrides(YAML::Node root,
                    const std::vector<std::pair<std::string, std::string>>& overrides,
                    const std::string& path) {
  for (const auto& [key, text] : overrides) {
    YAML::Node value;
    try {
      value = YAML::Load(text);
    } catch (const YAML::Exception&) {
      throw Error(path + ": " + key + ": not a valid YAML value: '" + text + "'");
    }
    // Walks the dotted key, making the mappings the file leaves out.
    std::vector<YAML::Node> chain{root};
    std::size_t start = 0;
    while (true) {
      const std::size_t dot = key.find('.', start);
      const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
      if (part.empty()) throw Error(path + ": " + key + ": not a key");
      YAML::Node parent = chain.back();
      if (!parent.IsMap()) throw Error(path + ": " + key + ": not a key of a mapping");
      if (dot == std::string::npos) {
        parent[part] = value;
        break;
      }
      if (!parent[part]) parent[part] = YAML::Node(YAML::NodeType::Map);
      chain.push_back(parent[part]);
      start = dot + 1;
    }
  }
}
}  // namespace

namespace {
// The checks that concern more than one key.
ControllerConfig Checked(const ControllerConfig& c, const std::string& where) {
  if (!c.tasks.momentum_constraint &&
      (c.tasks.torque_limits || c.tasks.joint_limit_time > 0 || c.tasks.knee_limit_time > 0))
    throw Error(where +
                ": tasks.momentum_constraint: false takes neither tasks.torque_limits nor "
                "tasks.joint_limit_time nor tasks.knee_limit_time (stage 2's bounds need the "
                "momentum constraint)");
  return c;
}
}  // namespace

ControllerConfig LoadControllerConfig(
    const std::string& path, const std::vector<std::pair<std::string, std::string>>& overrides) {
  YAML::Node root = LoadYamlFile(path);
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  ApplyOverrides(root, overrides, path);
  return Checked(LoadStrict<ControllerConfig>(root, path), path);
}

ControllerConfig WithOverrides(const ControllerConfig& config,
                               const std::vector<std::pair<std::string, std::string>>& overrides,
                               const std::string& where) {
  if (overrides.empty()) return config;
  YAML::Node root = YAML::Load(ToYaml(config));
  ApplyOverrides(root, overrides, where);
  return Checked(LoadStrict<ControllerConfig>(root, where), where);
}

namespace {
// A path given in a file is relative to that file; made absolute, so that
// the scenario.yaml a run writes runs again from any folder.
std::string Resolve(const std::string& path, const std::string& relative_to) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return fs::absolute(fs::path(relative_to).parent_path() / path).lexically_normal().string();
}
}  // namespace

namespace {
// A `gains:` mapping of dotted keys to values, taken out of `root`.
std::vector<std::pair<std::string, std::string>> TakeGains(YAML::Node root,
                                                           const std::string& where) {
  if (!root.IsMap() || !root["gains"]) return {};
  const YAML::Node g = root["gains"];
  auto gains = g.IsNull() ? std::vector<std::pair<std::string, std::string>>{}
                          : GainsOf(g, where + ": gains", "stepping.alpha", "0.6");
  root.remove("gains");
  return gains;
}
}  // namespace

Scenario LoadScenario(const std::string& path, bool check_files) {
  YAML::Node root = LoadYamlFile(path);
  auto gains = TakeGains(root, path);
  Scenario s = LoadStrict<Scenario>(root, path);
  s.gains = std::move(gains);
  s.source = path;
  if (!s.options.priority.empty()) ParsePriority(s.options.priority, path + ": options.priority");
  s.robot = s.robot.empty() ? DefaultRobotPath() : Resolve(s.robot, path);
  s.controller = s.controller.empty() ? DefaultControllerPath() : Resolve(s.controller, path);
  if (check_files) {
    CheckFile(s.robot, path + ": robot");
    CheckFile(s.controller, path + ": controller");
  }
  CheckScenarioTimes(s, path);
  return s;
}

namespace {
template <class T>
std::string Emit(const T& value) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  YamlSaver saver(&out);
  out << YAML::BeginMap;
  Serialize(&saver, const_cast<T*>(&value));
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}
}  // namespace

std::string ToYaml(const ControllerConfig& config) { return Emit(config); }

double TimeScale(const ControllerConfig& config, double com_height) {
  if (config.reference_com_height <= 0) return 1.0;
  if (!(com_height > 0)) throw Error("time scale: the standing CoM height must be above 0");
  return std::round(1000.0 * std::sqrt(com_height / config.reference_com_height)) / 1000.0;
}

ControllerConfig ScaleTimes(const ControllerConfig& config, double com_height) {
  const double t = TimeScale(config, com_height);
  if (t == 1.0) return config;
  ControllerConfig c = config;
  const double rate = 1.0 / t, stiffness = rate * rate;
  MomentumGains& m = c.momentum;
  TaskConfig& k = c.tasks;
  SteppingConfig& s = c.stepping;
  m.gamma_lp *= stiffness;
  m.gamma_ld *= rate;
  m.gamma_kd *= rate;
  m.upright_rate *= rate;
  for (double* kp : {&k.upper_body_kp, &k.posture_kp, &k.pelvis_kp, &k.leg_twist_kp, &k.swing_kp,
                     &k.swing_rot_kp, &s.crossover_swing_kp})
    *kp *= stiffness;
  for (double* kd : {&k.upper_body_kd, &k.posture_kd, &k.pelvis_kd, &k.leg_twist_kd, &k.swing_kd,
                     &k.swing_rot_kd, &s.crossover_swing_kd, &k.contact_kd})
    *kd *= rate;
  for (IndicatorGains* g : {&s.trigger, &s.lift, &s.target}) {
    g->d_l *= rate;
    g->d_k *= rate;
  }
  for (double* time :
       {&k.joint_limit_time, &k.knee_limit_time, &s.max_lift_time, &s.max_landing_time,
        &s.loose_foot_time, &s.settle_time, &s.recovery_time, &s.step_time})
    *time *= t;
  return c;
}

void CheckScenarioTimes(const Scenario& scenario, const std::string& name) {
  if (scenario.sim_time > kMaxSimTime)
    throw Error(fmt::format("{}: sim_time: expected at most {:g} s, got {:g}", name, kMaxSimTime,
                            scenario.sim_time));
  auto before_the_end = [&](double t, const std::string& key) {
    if (t >= scenario.sim_time)
      throw Error(
          fmt::format("{}: {}: expected a time before sim_time ({:g} s), got {:g}: it "
                      "would never happen",
                      name, key, scenario.sim_time, t));
  };
  for (std::size_t i = 0; i < scenario.pushes.size(); ++i)
    before_the_end(scenario.pushes[i].time, fmt::format("pushes[{}].time", i));
  for (std::size_t i = 0; i < scenario.boxes.size(); ++i)
    before_the_end(scenario.boxes[i].time, fmt::format("boxes[{}].time", i));
}

void CheckScenarioValues(const Scenario& scenario, const std::string& name) {
  LoadStrict<Scenario>(YAML::Load(Emit(scenario)), name);  // the loader's checks, on its text
  CheckScenarioTimes(scenario, name);
  WithOverrides(ControllerConfig{}, scenario.gains, name + ": gains");
  if (!scenario.options.priority.empty())
    ParsePriority(scenario.options.priority, name + ": options.priority");
  CheckFile(scenario.robot, name + ": robot");
  CheckFile(scenario.controller, name + ": controller");
}
std::string ToYaml(const Scenario& scenario) {
  std::string text = Emit(scenario);
  if (scenario.gains.empty()) return text;
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "gains" << YAML::Value << YAML::BeginMap;
  for (const auto& [key, value] : scenario.gains)
    out << YAML::Key << key << YAML::Value << YAML::Load(value);
  out << YAML::EndMap << YAML::EndMap;
  return text + out.c_str() + "\n";
}

}  // namespace mstep

// Configuration as data: the controller's gains, the robot's description and
// the scenarios are YAML files loaded into plain structs. Each struct has one
// Serialize() that drives both loading (with strict checks) and saving, so the
// two can never disagree. Defaults are the paper's values where it gives them.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mstep {

// An error in an input file: the message names the file, the key and what was
// expected, on one line.
class Error : public std::runtime_error {
 public:
  // Control characters (a newline from a bad input's text, say) are written
  // as escapes, so the message stays one line whatever the input held.
  explicit Error(const std::string& what) : std::runtime_error(OneLine(what)) {}

  static std::string OneLine(const std::string& text) {
    static const char* hex = "0123456789abcdef";
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (c == '\n') {
        out += "\\n";
      } else if (c == '\r') {
        out += "\\r";
      } else if (c == '\t') {
        out += "\\t";
      } else if (u < 0x20 || u == 0x7f) {
        out += "\\x";
        out += hex[u >> 4];
        out += hex[u & 15];
      } else {
        out += c;
      }
    }
    return out;
  }
};

// Which momentum the contact-force stage respects first when the desired rate
// is not admissible (the paper's Sec. II).
enum class Priority { kLinear, kAngular };

// What the target stepping point comes from (Sec. III-B): the paper's desired
// CoP of eq. (9)-(10) with the target gains, or the capture point of Pratt et
// al., one of the "other indicators" the paper names.
enum class StepIndicator { kDesiredCop, kCapturePoint };

// How the swing foot gets to s_des: the paper's trajectory-free way (reactive:
// toward s_proj, re-aimed every tick, landing when near it), or, for
// comparison, capture-point stepping's timed swing (timed: touchdown
// step_time after lift-off, the sole's height planned and the foot guided
// across to s_des in that time, straight, with no detour round the support
// foot; with the capture point as the target indicator, the target is the
// capture point predicted at the planned touchdown). See TimedSwing.
enum class SwingTiming { kReactive, kTimed };

// Range checks the loader applies to a number.
enum class Bound { kAny, kNonNegative, kPositive, kUnit };

// Eq. (1)-(2): gains of the desired momentum rate change.
struct MomentumGains {
  Eigen::Vector3d gamma_lp{40.0, 40.0, 40.0};  // Γ_lp (1/s²), eq. 1
  Eigen::Vector3d gamma_ld{12.0, 12.0, 12.0};  // Γ_ld (1/s), eq. 1
  Eigen::Vector3d gamma_kd{8.0, 8.0, 8.0};     // Γ_kd (1/s), eq. 2
  // k_d of postural balance (eq. 2): the angular momentum of the upper body
  // turning back to its default pose at this rate (1/s). 0: the paper's
  // k_d = 0, with which a bent trunk stays bent, as no momentum is left to
  // straighten it.
  double upright_rate = 2.0;
};

// Stage 1: admissible contact forces.
struct ContactConfig {
  double friction = 0.8;            // μ of the linearised pyramid (MJCF soles: 1.0)
  double priority_weight = 1000.0;  // weight ratio, prioritised : other
  double regularization = 1e-2;     // ε on the corner forces
  double sole_margin = 0.01;        // planned CoPs stay this far inside the sole edges (m)
  // true: each support sole's planned CoP stays where its ankle's motors can
  // hold it under the sole's share of the weight (FootModel::ankle_torque),
  // within the sole; false: anywhere on the sole (but with
  // TaskConfig::torque_limits, which plans so too).
  bool ankle_cop_limit = false;
};

// Stage 2: weights and PD gains of the secondary objectives.
struct TaskConfig {
  double momentum_weight = 1.0;
  double upper_body_weight = 2.5;
  double swing_foot_weight = 520.0;
  double posture_weight = 0.3;
  double pelvis_weight = 12.0;    // pelvis upright, heading free
  double leg_twist_weight = 1.0;  // legs' twist dofs held at the default pose
  double regularization = 1e-4;
  double upper_body_kp = 200.0, upper_body_kd = 28.0;  // default pose hold
  double posture_kp = 60.0, posture_kd = 15.0;         // weak whole-body hold
  double pelvis_kp = 100.0, pelvis_kd = 20.0;
  double leg_twist_kp = 100.0, leg_twist_kd = 20.0;
  double swing_kp = 420.0, swing_kd = 41.0;          // swing foot position
  double swing_rot_kp = 150.0, swing_rot_kd = 25.0;  // swing foot orientation
  double swing_max_acc = 88.0;   // bound on the swing foot's desired acceleration (m/s²)
  double contact_kd = 20.0;      // a_c = -K v_c against soft-contact drift
  // Stage 2's bounds: each motor's torque within its range, and each limited
  // joint's acceleration such that, held, it stops inside its range within
  // joint_limit_time (s; 0: no joint bounds). false: torques are clamped after
  // the solve (the motion planned is then not the one the motors make).
  // true also plans each support sole's CoP where its ankle holds it, as
  // ContactConfig::ankle_cop_limit does: stage 2 cannot move that torque.
  bool torque_limits = false;
  double joint_limit_time = 0.0;
  // The same bound on the knees alone (s; 0: none; joint_limit_time, if set,
  // bounds them too): a knee driven against its straight stop stalls the
  // legs there, the trunk left pitched, as the plan does not know the stop.
  double knee_limit_time = 0.0;
  // true: stage 2 meets the admissible momentum rate exactly (A q̈ = ḣ_a, a
  // hard constraint), so stage 3's torques agree with stage 1's contact
  // forces. false: the rate is an objective of weight momentum_weight, as the
  // other tasks, and the feet alone are held exactly; what the legs cannot
  // make is left out instead of asked of the arms.
  bool momentum_constraint = true;
  // Stage 3 adds each joint's MJCF frictionloss, f·tanh(v / friction_velocity),
  // with v the joint's velocity one time step on under the planned q̈
  // (rad/s or m/s; 0: off, the friction left to resist the motion planned).
  double friction_velocity = 0.0;
  // The joints a foot body carries (toes) are held at the standing pose by a
  // servo stiff enough that the robot's weight at the toe's lever (the sole
  // beyond the joint) turns them this far (rad), or as stiff as the toe's
  // inertia lets it be at the time step (MomentumController's ToeServoGains).
  double toe_give = 0.02;
};

// A desired-CoP indicator's gains (eq. 9-10).
struct IndicatorGains {
  double d_l = 4.0;
  double d_k = 4.0;
};

// Sec. III-IV: the reactive stepping controller.
struct SteppingConfig {
  IndicatorGains trigger{4.0, 4.0};  // paper: control trigger
  IndicatorGains lift{2.0, 2.0};     // paper: foot lifting timing
  IndicatorGains target{4.0, 25.0};  // paper: target stepping point
  StepIndicator target_indicator = StepIndicator::kDesiredCop;  // paper: the desired CoP
  SwingTiming swing_timing = SwingTiming::kReactive;            // paper: trajectory-free
  double step_time = 0.2;            // timed swing: lift-off to touchdown (s)
  double swing_height = 0.094;       // timed swing: the sole's rise at mid-swing (× L_leg)
  double lift_polygon_scale = 0.7;   // paper: 70 % of the support polygon
  // Lengths are in units of the robot's own (see StepLengths): the stance
  // width w (between the soles' centres, standing), the leg length L_leg (hip
  // joint to sole, straight) and the sole length.
  double lift_clearance = 0.047;  // the sole rises this high before moving toward s_proj (× L_leg)
  double alpha = 0.56;            // CoM shift toward the support foot, eq. 4 (× w/2)
  double lift_length_scale = 0.8;     // paper: L = 80 % while lifting
  double landing_distance = 0.02;     // paper: 2 cm to s_proj
  double max_lift_time = 0.07;        // or this long in the lifting phase (s)
  bool lift_time_from_clearance = false;  // max_lift_time counts from lift_clearance reached
  double max_landing_time = 0.45;     // then the foot is planted where it is (s)
  double landing_depth = 0.0;         // the landing aims at least this far below the sole (× L_leg)
  // A landing sole within this height of the support sole's is aimed at least
  // this far below it (× L_leg; 0: off): the last of its way down is not left
  // to the swing's PD loop closing on the ground, ever more slowly.
  double touchdown_depth = 0.0;
  // Landing: L at least reaches s_des, and the foot meets the ground under s_proj.
  bool land_on_ground = true;
  double leg_use = 0.85;              // fraction of the leg length a stance leg extends to
  // Before the landing, the CoM height target takes at most this much of the
  // weight off the support leg (× m g; 1: no limit).
  double lift_unloading = 1.0;
  double l0 = 1.33;                   // collision avoidance: half base of the triangle (× w)
  double ld = 0.96;                   // collision avoidance: height of the triangle (× L_leg)
  // The swing sole keeps this clear of the support sole and shank (× sole length; 0: off).
  double swing_clearance = 0.08;
  double max_step_length = 0.9;  // s_des is kept this close to the support foot (× L_leg)
  double min_step_width = 1.2;   // s_des kept this far to the swing foot's side (× w)
  // s_des this far across the support foot makes a crossover step (× w).
  double crossover_depth = 0.53;
  // A step that has become a crossover stays one until s_des is back on the
  // swing foot's side of the support foot's centre (off: it is decided anew
  // each tick at crossover_depth, both ways).
  bool crossover_hold = false;
  // A crossover's s_des is kept at most this far across the support foot's
  // centre (× w; 0: no bound): the crossed legs land within reach of the
  // step that uncrosses them, rather than chasing a target that runs ahead.
  double crossover_reach = 0.0;
  // A foot without ankle roll (RobotModel: no joint below the knee rolls the
  // sole) is landed at its standing offset across from the pelvis, where the
  // leg stands upright in the frontal plane and the sole lies flat.
  bool upright_leg_landing = false;
  // A crossover's swing foot goes the long way round the support foot: its own
  // position gains and acceleration bound (0: unbounded).
  double crossover_swing_kp = 1000.0, crossover_swing_kd = 63.0;
  // A crossover's s_des leaves the avoidance triangle by its rear edge, so the
  // foot passes behind the support heel (the paper: by the nearer edge).
  bool crossover_behind = true;
  // Which foot swings. The paper: the one farther from the target (a target
  // beside the stance makes a crossover). With side_step, a target beside the
  // stance, beyond the near foot, is stepped to by the near foot (a side step).
  bool side_step = false;
  // While the CoM moves, the foot behind along its motion swings, if the feet
  // are more than half a sole length apart along it (the paper: the farther;
  // with side_step, the side step's choice stands).
  bool trailing_foot = true;
  // A foot off the ground for loose_foot_time (s) supports nothing: the
  // support polygon is the other foot's, and the foot off the ground is the
  // one that steps (false: the paper's polygon of both feet; a robot's own
  // gain, see models/berkeley_humanoid.yaml).
  bool loose_foot_steps = false;
  double loose_foot_time = 0.05;
  double settle_time = 0.05;      // after touchdown, before deciding again (s)
  double recovery_time = 0.7;     // after a touchdown, balance keeps the stepping priority (s)
};

// The whole controller: what config/paper.yaml holds.
struct ControllerConfig {
  MomentumGains momentum;
  ContactConfig contact;
  TaskConfig tasks;
  SteppingConfig stepping;
  Priority balance_priority = Priority::kLinear;            // postural balance, stepping off
  Priority balance_priority_stepping = Priority::kAngular;  // postural balance, stepping on
  Priority stepping_priority = Priority::kAngular;          // paper: while stepping
  // The standing CoM height z_ref the file's times, rates and stiffnesses are
  // given for (m; 0: used as given). A robot whose CoM stands at z falls as a
  // pendulum of time constant √(z/g), so its controller takes them scaled by
  // TimeScale (ScaleTimes): shorter and stiffer on a smaller robot.
  double reference_com_height = 0.87;
};

// The ratio of a robot's time constant to the reference's, √(z / z_ref) for
// a robot whose CoM stands `com_height` high, rounded to a thousandth (1
// when z_ref is 0). A robot within 0.1 % of it keeps the file's values bit for bit.
double TimeScale(const ControllerConfig& config, double com_height);

// `config` for a robot of time scale t = TimeScale(config, com_height): each
// time (s) multiplied by t, each rate (1/s: the momentum and task damping
// gains, the indicators' d_l and d_k, upright_rate, contact_kd) divided by it,
// each stiffness (1/s²) divided by t². Lengths are scaled by the robot's own
// (StepLengths), accelerations (swing_max_acc) and weights are kept, and so is
// friction_velocity, a property of the joints' friction, not of balance.
ControllerConfig ScaleTimes(const ControllerConfig& config, double com_height);

// A horizontal force on a body, held for a while.
struct Push {
  double time = 0.0;
  double duration = 0.0;
  double force = 0.0;                               // N
  double heading_deg = 0.0;                         // 0 = robot's forward (+x), 90 = its left (+y)
  std::string body;                                 // empty: the robot's trunk
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // in the body frame (m)
};

// A box thrown at the robot.
struct Box {
  double time = 0.0;                    // when it is released (s)
  double mass = 3.0;                    // kg
  Eigen::Vector3d size{0.2, 0.2, 0.2};  // edge lengths (m)
  double speed = 5.0;                   // m/s along heading
  double heading_deg = 0.0;             // direction of travel; 180 flies toward -x
  double height = 1.1;                  // release height = impact height (m)
};

struct ScenarioOptions {
  bool stepping = true;
  bool collision_avoidance = true;
  std::string priority;  // "linear" or "angular"; empty: the controller's
  // A run that takes longer than this on the wall clock is stopped (s): no
  // input may make a run go on for ever.
  double max_wall_time = 600.0;
};

// The longest run a scenario, a push or a sweep may ask for (s). A push and
// its recovery take seconds; an hour is 3.6 M control ticks, whose log is
// 2.4 GB (kept in memory from Python). Longer is taken for a slip of the
// keyboard, not run until max_wall_time stops it.
inline constexpr double kMaxSimTime = 3600.0;

struct Scenario {
  std::string robot;       // robot description (resolved path)
  std::string controller;  // controller gains (resolved path)
  double sim_time = 5.0;
  std::vector<Push> pushes;
  std::vector<Box> boxes;
  ScenarioOptions options;
  // Gains set for this run, as the gains file's dotted keys and YAML values
  // (("stepping.alpha", "0.6")): applied last, over the gains file and the
  // robot's own gains. A scenario file's `gains:` mapping.
  std::vector<std::pair<std::string, std::string>> gains;
  // What the scenario's errors name it by: its file, as LoadScenario sets it,
  // or "scenario" for one built in code. Not a key of the file.
  std::string source = "scenario";
};

// How many one-letter edits (insert, delete, change, or swap two neighbours)
// turn a into b.
std::size_t EditDistance(const std::string& a, const std::string& b);
// The one of `words` that `word` most likely misspells: one that begins with
// it, else the nearest within a few edits; "" when none is near.
std::string NearestWord(const std::string& word, const std::vector<std::string>& words);

// Where the project's models/ and config/ live.
std::string DataDir();
// "cannot open file", and for a relative path that names one of the shipped
// files (models/, config/, scenarios/ under DataDir()), where that one lies.
std::string CannotOpen(const std::string& path);
std::string DefaultRobotPath();
std::string DefaultControllerPath();
// Throws Error "what: file not found: path", "what: expected a file, got a
// folder: path" (or a device or pipe), or "what: permission denied: path"; a
// path the system cannot take (too long) is not found.
void CheckFile(const std::string& path, const std::string& what);

// Each throws Error with "file: key: expected ..." on bad input.
ControllerConfig LoadControllerConfig(const std::string& path);
// `config` with dotted keys replaced by YAML values (a robot description's
// `controller:`); errors name `where` and the key.
ControllerConfig WithOverrides(const ControllerConfig& config,
                               const std::vector<std::pair<std::string, std::string>>& overrides,
                               const std::string& where);
// The same, with keys replaced: ("stepping.alpha", "0.06"), each value YAML
// text; checked as strictly as the file.
ControllerConfig LoadControllerConfig(
    const std::string& path, const std::vector<std::pair<std::string, std::string>>& overrides);
// Where the data (models/, config/, scenarios/, plots/) lie from now on, for
// a package that ships them elsewhere (MSTEP_DATA_DIR still wins).
void SetDataDir(const std::string& dir);
// check_files false leaves the robot and controller files unchecked, for a
// caller that replaces them (the command line's --robot) and checks after.
Scenario LoadScenario(const std::string& path, bool check_files = true);
// The checks LoadScenario makes, on a scenario built in code; `name` stands
// for the file in the message.
void CheckScenarioValues(const Scenario& scenario, const std::string& name);
// Every push and box before the run's end (sim_time): one after it never
// happens, and the run would be judged without it.
void CheckScenarioTimes(const Scenario& scenario, const std::string& name);
Priority ParsePriority(const std::string& text, const std::string& where);
const char* PriorityName(Priority p);
const char* StepIndicatorName(StepIndicator i);
const char* SwingTimingName(SwingTiming t);

// YAML text of a config or scenario (the same Serialize as loading).
std::string ToYaml(const ControllerConfig& config);
std::string ToYaml(const Scenario& scenario);

}  // namespace mstep

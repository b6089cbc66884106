#include "mstep/controller.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace mstep {

namespace {
constexpr double kLiftClearance = 0.01;  // m above the support sole: lifted off
// A timed swing past its planned touchdown aims this far below the ground (m).
constexpr double kTimedPressDepth = 0.02;
// With lift_time_from_clearance, a sole that has not cleared after this many
// max_lift_times lands anyway (measured on the T1: 2 cuts its lifts short).
constexpr double kMaxLiftTimesUncleared = 3.0;
constexpr std::size_t kStepsReserved = 4096;

// A foot on the ground: in contact, or level and low (contact chatters). A
// foot clearly lifted or tipped carries no force.
bool FootDown(const RobotState& s, int side) {
  const FootState& f = s.feet[side];
  const double ground = s.feet[1 - side].position.z();
  return f.contact || (f.position.z() < ground + 0.01 && f.rotation(2, 2) > std::cos(0.15));
}

// A foot clearly off the ground: no contact, and its sole centre above the
// other's by the lift-off clearance (a foot bouncing as it lands, or tipped
// on an edge, is not).
bool FootLifted(const RobotState& s, int side) {
  const FootState& f = s.feet[side];
  return !f.contact && f.position.z() > s.feet[1 - side].position.z() + kLiftClearance;
}
}  // namespace

const char* PhaseName(Phase p) {
  switch (p) {
    case Phase::kBalance:
      return "balance";
    case Phase::kPreparatory:
      return "preparatory";
    case Phase::kLifting:
      return "lifting";
    case Phase::kLanding:
      return "landing";
    case Phase::kCount:
      break;
  }
  return "?";
}

Phase NextPhase(Phase current, const PhaseSignals& s) {
  switch (current) {
    case Phase::kBalance:
      return s.stepping_enabled && s.settled && s.trigger_outside ? Phase::kPreparatory
                                                                  : Phase::kBalance;
    case Phase::kPreparatory:
      if (s.lift_outside) return Phase::kLifting;
      return s.recovered ? Phase::kBalance : Phase::kPreparatory;
    case Phase::kLifting:
      if (s.touchdown) return Phase::kBalance;
      return s.near_target ? Phase::kLanding : Phase::kLifting;
    case Phase::kLanding:
      return s.touchdown ? Phase::kBalance : Phase::kLanding;
    case Phase::kCount:
      break;
  }
  return Phase::kBalance;
}

Controller::Controller(const RobotModel& robot, const ControllerConfig& config,
                       const ControlOptions& options)
    : robot_(robot),
      config_(ScaleTimes(config, robot.standing_com_height)),
      options_(options),
      momentum_(robot, config_),
      lengths_(ScaleStepLengths(config_.stepping, LengthsOf(robot))),
      gravity_(-robot.m()->opt.gravity[2]) {
  // Room for the steps of a long loop (a step each 0.25 s for 17 min), so a
  // step's record is not what makes a tick allocate.
  steps_.reserve(kStepsReserved);
  outputs_.qacc.setZero(robot.nv());
  outputs_.tau.setZero(robot.nv());
  outputs_.ctrl.setZero(robot.m()->nu);
}

// s_des from the target indicator, kept within reach of the support foot and,
// if enabled, out of the collision-avoidance triangle.
void Controller::StepTarget(const RobotState& s) {
  const Side support = Other(swing_);
  const Eigen::Vector2d sup = s.foot(support).position.head<2>();
  Eigen::Vector2d s_des = telemetry_.p_target;
  // A timed swing steps onto the capture point as it will be at the planned
  // touchdown, the CoP meanwhile on the support sole.
  if (config_.stepping.swing_timing == SwingTiming::kTimed &&
      config_.stepping.target_indicator == StepIndicator::kCapturePoint) {
    const double h = std::max(s.com.z() - s.foot(support).position.z(), 1e-3);
    s_des = PredictedCapturePoint(s_des, sup, std::sqrt(gravity_ / h), TimeToTouchdown(s));
  }
  const Eigen::Vector2d reach = s_des - sup;
  const double max_len = lengths_.max_step_length;
  if (reach.norm() > max_len) s_des = sup + max_len * reach.normalized();
  // Keep a stance width on the swing foot's own side (a forward push puts
  // s_des on the midline); clearly across the support foot is a crossover
  // step. The choice is made anew each tick (holding it from the lift
  // through the swing was measured and recovers fewer pushes).
  const double w = lengths_.min_step_width;
  Eigen::Vector2d lateral = s.foot(support).rotation.col(1).head<2>().normalized();
  if (support == Side::kLeft) lateral = -lateral;  // toward the swing side
  if (w > 0) {
    const double d = (s_des - sup).dot(lateral);
    const bool held = crossover_ && config_.stepping.crossover_hold;
    crossover_ = held ? d < 0.0 : d < -lengths_.crossover_depth;
    if (!crossover_ && d < w) s_des += (w - d) * lateral;
    const double reach = lengths_.crossover_reach;
    if (crossover_ && reach > 0 && d < -reach) s_des += (-reach - d) * lateral;
  }
  // A foot without ankle roll lies flat only with its leg upright in the
  // frontal plane: it lands at its standing offset across from the pelvis.
  if (config_.stepping.upright_leg_landing && !crossover_ &&
      robot_.foot(swing_).ankle_roll_dofs.empty()) {
    const double offset = 0.5 * robot_.default_stance.norm();
    const double d = (s_des - s.pelvis_position.head<2>()).dot(lateral);
    s_des += (offset - d) * lateral;
  }
  telemetry_.s_des_raw = s_des;
  // A crossover lands behind the support foot, not in front: the swing foot
  // then goes round the support heel, where there is room, rather than
  // between the support shank and toes, where the legs tangle.
  const Eigen::Vector2d rear_across = RearCrossoverSide(
      s.foot(swing_).position.head<2>(), sup, s.foot(support).rotation.col(0).head<2>(), lateral);
  const bool rear = crossover_ && config_.stepping.crossover_behind;
  telemetry_.avoidance_active =
      options_.collision_avoidance &&
      AvoidFootCollision(s.foot(swing_).position.head<2>(), sup, lengths_.l0, lengths_.ld, &s_des,
                         rear ? &rear_across : nullptr);
  telemetry_.s_des = s_des;
  telemetry_.has_step_target = true;
  telemetry_.crossover = crossover_;
}

// Inputs of the momentum controller while stepping (Sec. III-A to III-C).
void Controller::SteppingInputs(const RobotState& s) {
  const SteppingConfig& c = config_.stepping;
  const Side support = Other(swing_);
  const FootState& sup = s.foot(support);
  MomentumInputs& in = inputs_;
  in.priority = config_.stepping_priority;
  // k̇_d by eq. 2, k̇_d = Γ_kd (k_d - k). The paper says both that it uses
  // eq. 2 while stepping and that k̇_d is set to zero (Sec. III); mstep takes
  // eq. 2, so k is damped (with upright_rate 0 that is eq. 2 with k_d = 0,
  // not k̇_d = 0). k_d is not 0 but the upper body turning back to its
  // default pose (as in postural balance): with the momentum met exactly,
  // k_d = 0 leaves a trunk that a swing has bent bent. Not the
  // pelvis turning back upright, as postural balance adds: measured with it
  // (8 headings, 3 start times), humanoid56 recovered 368 of 576 pushes
  // against 406 (forward 110 N against 200 N), the H1 227 of 456 against 243.
  in.kdot_d = DesiredAngularMomentumRate(config_.momentum, s,
                                         UprightAngularMomentum(robot_, s, config_.momentum));

  // r*_Gd over the middle of the feet (eq. 4, 6) and l_d = l horizontally in
  // eq. 1, in every phase of the step: the horizontal momentum the push gave
  // is accepted, not damped. The paper's eq. 3 (preparatory phase) is
  // l̇_d = l̇; read as l_d = l, as eq. 5 has it for lifting and landing, the
  // CoM spring Γ_lp toward r_Gd still acts, which eq. 4's shift toward the
  // support foot needs. Vertically l_d = 0, and the CoM is held at r_Gd. The paper holds the
  // current CoM height; here the height is that at which both legs reach
  // across the stride to s_des (lower for a longer step), so the legs are
  // never asked to reach beyond their length.
  const double stride = (telemetry_.s_des - sup.position.head<2>()).norm();
  const double reach = c.leg_use * robot_.leg_length;
  const double hip = std::sqrt(std::max(reach * reach - 0.25 * stride * stride, 0.0));
  const double drop = std::max(0.0, robot_.standing_hip_height - hip);
  Eigen::Vector3d r_Gd = MidFeetCom(s, robot_.standing_com_height - drop);
  Eigen::Vector3d l_d(s.l.x(), s.l.y(), 0.0);
  if (phase_ == Phase::kPreparatory) {
    // Eq. 4: shift toward the support foot along the pelvis' lateral axis.
    Eigen::Vector3d s_lat = robot_.PelvisFrame(s.pelvis_rotation).col(1);
    s_lat.z() = 0;
    s_lat.normalize();
    if (support == Side::kRight) s_lat = -s_lat;
    r_Gd += lengths_.alpha * s_lat;
    in.support = {true, true};
    in.has_swing = false;
    telemetry_.detour_active = false;
  } else {
    in.support = {support == Side::kLeft, support == Side::kRight};
    in.has_swing = true;
    in.swing = swing_;
    SetSwingGains(crossover_, &in);
    // Fig. 6: s_proj at L from the CoM toward s_des.
    const double reach = (s.com - sup.position).norm();
    const Eigen::Vector3d s_des3(telemetry_.s_des.x(), telemetry_.s_des.y(), sup.position.z());
    double L = phase_ == Phase::kLifting ? c.lift_length_scale * reach : reach;
    // Landing on a bent support leg, s_proj at the support foot's distance can
    // stay above the ground; aim at least at the ground (s_des itself).
    if (phase_ == Phase::kLanding && c.land_on_ground) L = std::max(L, (s_des3 - s.com).norm());
    telemetry_.s_proj = ProjectStepTarget(s.com, s_des3, L);
    const FootState& sw = s.foot(swing_);
    in.swing_position_d = telemetry_.s_proj;
    const FootModel& fm = robot_.feet[Index(support)];
    const FootModel& fs = robot_.feet[Index(swing_)];
    const Eigen::Vector2d forward = sup.rotation.col(0).head<2>().normalized();
    const bool detour_on = options_.collision_avoidance && lengths_.swing_clearance > 0;
    Eigen::Vector2d clear_spot;
    const bool above_support =
        !ClearOfSupportSole(sw.position.head<2>(), sup.position.head<2>(), forward, fm, fs,
                            lengths_.swing_clearance, &clear_spot);
    in.swing_velocity_d.setZero();  // v_d and a_d: the paper's 0
    in.swing_acceleration_d.setZero();
    if (c.swing_timing == SwingTiming::kTimed) {
      // Capture-point stepping's swing instead: down on s_des at the
      // planned time, then pressed down there until the sole is down.
      const double left = TimeToTouchdown(s);
      const SwingPoint p =
          TimedSwing(sw.position.head<2>(), sw.velocity.head<2>(), telemetry_.s_des,
                     sup.position.z(), lengths_.swing_height, c.step_time, c.step_time - left);
      in.swing_position_d = p.position;
      in.swing_velocity_d.head<3>() = p.velocity;
      in.swing_acceleration_d = p.acceleration;
      if (left <= 0) in.swing_position_d.z() -= kTimedPressDepth;
    } else if (phase_ == Phase::kLanding && s.time - phase_start_ >= c.max_landing_time) {
      // A landing that cannot catch a target running ahead plants the foot
      // where it is; the next step takes what momentum is left. Not on top of
      // the support foot, though: a sole above it goes on round it first.
      const Eigen::Vector2d plant = detour_on ? clear_spot : sw.position.head<2>();
      in.swing_position_d << plant, sup.position.z() - 0.05;
    } else if (phase_ == Phase::kLanding && c.land_on_ground) {
      // A landing meets the ground under s_proj: straight at s_proj, which
      // lies below the ground when L exceeds the reach to s_des, the foot
      // would come down short of it, by up to 0.1 m. With a straight support
      // leg s_proj lies on the ground, and the foot comes down to it ever
      // more slowly: landing_depth aims it deeper.
      const double depth =
          lengths_.landing_depth > 0
              ? std::min(telemetry_.s_proj.z(), sup.position.z() - lengths_.landing_depth)
              : telemetry_.s_proj.z();
      in.swing_position_d =
          LandingAim(sw.position, telemetry_.s_proj.head<2>(), sup.position.z(), depth);
      // The last of the way down, below the ground, so that the sole touches
      // it in a time the swing's gains set, not when millimetres decide.
      const double td = lengths_.touchdown_depth;
      if (td > 0 && sw.position.z() - sup.position.z() < td)
        in.swing_position_d.z() = std::min(in.swing_position_d.z(), sup.position.z() - td);
    }
    // Around the support foot, not through it (Sec. III-D): moving s_des
    // alone leaves the straight path to it crossing the support leg.
    telemetry_.detour_active = false;
    if (detour_on) {
      const KeepOut box = SupportKeepOut(fm, fs, lengths_.swing_clearance);
      const Eigen::Vector2d half(0.5 * (box.front - box.back), box.half_width);
      const Eigen::Vector2d center =
          sup.position.head<2>() + 0.5 * (box.front + box.back) * forward;
      Eigen::Vector2d via;
      if (DetourAroundSupport(sw.position.head<2>(), in.swing_position_d.head<2>(), center, forward,
                              half, kDetourLookahead, &via)) {
        in.swing_position_d.head<2>() = via;
        telemetry_.detour_active = true;
      }
      // A swing sole over the support sole stays above it.
      if (telemetry_.detour_active || above_support)
        in.swing_position_d.z() = std::max(in.swing_position_d.z(), sup.position.z() + box.height);
    }
    // Lift-off first: a sole still on the ground would be dragged by friction.
    if (phase_ == Phase::kLifting && c.swing_timing == SwingTiming::kReactive &&
        sw.position.z() < sup.position.z() + lengths_.lift_clearance)
      in.swing_position_d.head<2>() = sw.position.head<2>();
    // Level sole, heading as the support foot's.
    const Eigen::Vector3d fwd = sup.rotation.col(0);
    const double yaw = std::atan2(fwd.y(), fwd.x());
    in.swing_rotation_d = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  telemetry_.r_Gd = r_Gd;
  in.ldot_d = DesiredLinearMomentumRate(config_.momentum, robot_.mass, r_Gd, s, l_d);
  // Until the landing, the lower stepping height is approached no faster than
  // the support leg stays loaded: asked for at once, it plans the support
  // force down to half the weight, and a swing sole lifting from a falling
  // hip barely rises before the lift times out.
  if (phase_ != Phase::kLanding && c.lift_unloading < 1.0)
    in.ldot_d.z() = std::max(in.ldot_d.z(), -c.lift_unloading * robot_.mass * gravity_);
}

// A foot meant to support that has lost the ground carries no force: it is
// brought back down, level, where it is, and the other foot supports alone.
void Controller::PlaceLooseFoot(const RobotState& s) {
  const bool left = FootDown(s, 0), right = FootDown(s, 1);
  if (left == right) return;  // both down, or both up (nothing to stand on)
  const Side loose = left ? Side::kRight : Side::kLeft;
  const FootState& f = s.foot(loose);
  const FootState& other = s.foot(Other(loose));
  inputs_.support = {left, right};
  inputs_.has_swing = true;
  inputs_.swing = loose;
  inputs_.swing_position_d << f.position.x(), f.position.y(), other.position.z() - 0.01;
  const Eigen::Vector3d fwd = f.rotation.col(0);
  inputs_.swing_rotation_d =
      Eigen::AngleAxisd(std::atan2(fwd.y(), fwd.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  inputs_.swing_velocity_d.setZero();
  inputs_.swing_acceleration_d.setZero();
  SetSwingGains(false, &inputs_);
}

double Controller::TimeToTouchdown(const RobotState& s) const {
  const double step_time = config_.stepping.step_time;
  if (phase_ != Phase::kLifting && phase_ != Phase::kLanding) return step_time;
  return std::max(0.0, step_time - (s.time - steps_.back().lift_time));
}

int Controller::LiftedFoot(const RobotState& s) const {
  const SteppingConfig& c = config_.stepping;
  auto off = [&](int side) {
    return lifted_since_[side] >= 0 && s.time - lifted_since_[side] >= c.loose_foot_time;
  };
  if (!c.loose_foot_steps || off(0) == off(1)) return -1;
  const int side = off(0) ? 0 : 1;
  const bool just_landed = !steps_.empty() && Index(steps_.back().foot) == side &&
                           s.time - last_touchdown_ < c.recovery_time;
  return just_landed ? -1 : side;
}

// The swing foot's gains: a crossover's own, or the swing task's.
void Controller::SetSwingGains(bool crossover, MomentumInputs* in) const {
  const SteppingConfig& c = config_.stepping;
  const TaskConfig& t = config_.tasks;
  in->swing_kp = crossover ? c.crossover_swing_kp : t.swing_kp;
  in->swing_kd = crossover ? c.crossover_swing_kd : t.swing_kd;
  in->swing_max_acc = crossover ? 0.0 : t.swing_max_acc;  // a crossover: unbounded
}

void Controller::EnterPhase(Phase next, const RobotState& s) {
  if (next == phase_) return;
  if (next == Phase::kPreparatory) {
    // The foot of a step that has just ended (the robot still recovering from it).
    const bool recent = !steps_.empty() && s.time - last_touchdown_ < config_.stepping.recovery_time;
    const Side last = recent ? steps_.back().foot : Side::kLeft;
    swing_ = ChooseSwingFoot(s.feet[0].position.head<2>(), s.feet[1].position.head<2>(),
                             telemetry_.p_target, config_.stepping.side_step,
                             recent ? &last : nullptr);
    // While the CoM moves, the foot behind along its motion steps: lifting the
    // foot ahead, which the CoM is moving over, would leave it falling past
    // the rear one (the paper's farther foot can be either, after a step).
    if (config_.stepping.trailing_foot && !config_.stepping.side_step)
      TrailingFoot(s.feet[0].position.head<2>(), s.feet[1].position.head<2>(), s.com_vel.head<2>(),
                   lengths_.foot_margin, &swing_);
    // A step is taken by a foot that is off the ground, if one is: lifting
    // the only foot that stands would leave nothing to stand on.
    if (const int lifted = LiftedFoot(s); lifted >= 0) swing_ = static_cast<Side>(lifted);
    swing_lifted_ = false;
    clear_since_ = -1.0;
    crossover_ = false;
  }
  if (next == Phase::kLifting) {
    StepRecord step;
    step.foot = swing_;
    step.lift_time = s.time;
    step.lift_pos = s.foot(swing_).position.head<2>();
    // Each foot's CoP as the last tick planned it, in the foot's frame about
    // the sole centre (the paper's Fig. 5).
    for (int side = 0; side < 2; ++side) {
      const FootState& f = s.feet[side];
      step.lift_cop[side] =
          (f.rotation.transpose() * (outputs_.feet[side].cop - f.position)).head<2>();
    }
    steps_.push_back(step);
  }
  if (next == Phase::kBalance && (phase_ == Phase::kLifting || phase_ == Phase::kLanding)) {
    StepRecord& step = steps_.back();
    step.land_time = s.time;
    step.land_pos = s.foot(swing_).position.head<2>();
    step.length = (step.land_pos - step.lift_pos).norm();
    step.crossover = crossover_;
    last_touchdown_ = s.time;
  }
  phase_ = next;
  phase_start_ = s.time;
}

void Controller::Tick(const mjData* d, const RobotState& s, double* ctrl) {
  const SteppingConfig& c = config_.stepping;
  const double m = robot_.mass;
  const double ground = 0.5 * (s.feet[0].position.z() + s.feet[1].position.z());
  ControllerTelemetry& t = telemetry_;
  t.p_trigger = DesiredCop(s, m, gravity_, ground, c.trigger);
  t.p_lift = DesiredCop(s, m, gravity_, ground, c.lift);
  t.p_target = c.target_indicator == StepIndicator::kCapturePoint
                   ? CapturePoint(s, gravity_, ground)
                   : DesiredCop(s, m, gravity_, ground, c.target);

  for (int side = 0; side < 2; ++side) {
    if (!FootLifted(s, side))
      lifted_since_[side] = -1.0;
    else if (lifted_since_[side] < 0)
      lifted_since_[side] = s.time;
  }

  // Events for the transition function.
  const std::array<bool, 2> both{true, true};
  const bool single = phase_ == Phase::kLifting || phase_ == Phase::kLanding;
  // The support polygon: of both feet (the paper's), or, with
  // loose_foot_steps, of the feet on the ground: a foot that has come off it
  // (a rear foot a straight leg no longer reaches) supports nothing, and a
  // CoM beyond the other foot's sole is a reason to step.
  std::array<bool, 2> supp = both;
  if (single) {
    supp = {swing_ != Side::kLeft, swing_ != Side::kRight};
  } else if (const int lifted = LiftedFoot(s); lifted >= 0) {
    supp[lifted] = false;
  }
  t.polygon = ComputeSupportPolygon(s, supp);
  PhaseSignals sig;
  sig.stepping_enabled = options_.stepping;
  sig.trigger_outside = !t.polygon.Contains(t.p_trigger);
  sig.settled = s.time - last_touchdown_ >= c.settle_time;
  sig.lift_outside =
      phase_ == Phase::kPreparatory && !t.polygon.Contains(t.p_lift, c.lift_polygon_scale);
  sig.recovered = phase_ == Phase::kPreparatory && !sig.trigger_outside;
  if (single) {
    const FootState& sw = s.foot(swing_);
    // Lifted once clear of the ground, so contact chatter at lift-off is no touchdown.
    if (FootLifted(s, Index(swing_))) swing_lifted_ = true;
    // In the landing phase any contact is a touchdown: a sole that never rose
    // clear (a slow lift on a heavy robot) and is down again ends its step,
    // rather than hold the robot in single support until it falls.
    sig.touchdown = sw.contact && (swing_lifted_ || phase_ == Phase::kLanding);
    // The lift's time-out: from lift-off (the default), or from the moment
    // the sole clears lift_clearance, so that a heavy robot's slow lift-off
    // is not cut short into a landing aimed from a sole a few mm up.
    if (clear_since_ < 0 &&
        sw.position.z() >= s.foot(Other(swing_)).position.z() + lengths_.lift_clearance)
      clear_since_ = s.time;
    const double lifting_for = s.time - phase_start_;
    const bool lift_over = c.lift_time_from_clearance
                               ? (clear_since_ >= 0 && s.time - clear_since_ >= c.max_lift_time) ||
                                     lifting_for >= kMaxLiftTimesUncleared * c.max_lift_time
                               : lifting_for >= c.max_lift_time;
    sig.near_target = (sw.position - t.s_proj).norm() < c.landing_distance ||
                      (phase_ == Phase::kLifting && lift_over);
    // A timed swing: the landing is its second half.
    if (c.swing_timing == SwingTiming::kTimed)
      sig.near_target = TimeToTouchdown(s) <= 0.5 * c.step_time;
  }
  EnterPhase(NextPhase(phase_, sig), s);
  t.phase = phase_;
  t.swing = swing_;

  if (phase_ == Phase::kBalance) {
    // Just after a step the feet are apart and the body still moving: the
    // hip strategy would fold the trunk, so the stepping priority holds on.
    const bool recovering = s.time - last_touchdown_ < config_.stepping.recovery_time;
    inputs_ = PosturalBalance(robot_, s, config_,
                              recovering ? config_.stepping_priority : options_.balance_priority);
    t.r_Gd = MidFeetCom(s, StanceComHeight(robot_, s));
    t.has_step_target = false;
    t.avoidance_active = t.detour_active = t.crossover = false;
  } else {
    StepTarget(s);
    SteppingInputs(s);
  }
  if (phase_ == Phase::kBalance || phase_ == Phase::kPreparatory) PlaceLooseFoot(s);
  if (!momentum_.Compute(d, s, inputs_, &outputs_)) ++solver_failures_;
  for (int a = 0; a < robot_.m()->nu; ++a) ctrl[a] = outputs_.ctrl[a];
}

}  // namespace mstep

#include "mstep/stepping_geometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace mstep {

RobotLengths LengthsOf(const RobotModel& robot) {
  RobotLengths r;
  r.stance_width = robot.default_stance.norm();
  r.leg_length = robot.leg_length;
  r.sole_length = std::min(robot.feet[0].length, robot.feet[1].length);
  return r;
}

StepLengths ScaleStepLengths(const SteppingConfig& c, const RobotLengths& r) {
  StepLengths s;
  s.alpha = c.alpha * 0.5 * r.stance_width;
  s.lift_clearance = c.lift_clearance * r.leg_length;
  s.landing_depth = c.landing_depth * r.leg_length;
  s.touchdown_depth = c.touchdown_depth * r.leg_length;
  s.swing_height = c.swing_height * r.leg_length;
  s.l0 = c.l0 * r.stance_width;
  s.ld = c.ld * r.leg_length;
  s.swing_clearance = c.swing_clearance * r.sole_length;
  s.max_step_length = c.max_step_length * r.leg_length;
  s.min_step_width = c.min_step_width * r.stance_width;
  s.crossover_depth = c.crossover_depth * r.stance_width;
  s.crossover_reach = c.crossover_reach * r.stance_width;
  s.foot_margin = 0.5 * r.sole_length;
  return s;
}

Side ChooseSwingFoot(const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                     const Eigen::Vector2d& target, bool side_step, const Side* last_swing) {
  if (side_step) {
    // Beside the stance, beyond a foot: that foot steps out to it, unless it
    // has just done so; then the other follows it.
    const Eigen::Vector2d across = left - right;  // toward the left foot
    const double half = 0.5 * across.norm();
    if (half > 1e-6) {
      const Eigen::Vector2d unit = across / (2 * half), forward(unit.y(), -unit.x());
      const Eigen::Vector2d from_mid = target - 0.5 * (left + right);
      const double offset = from_mid.dot(unit);
      // Ahead of the stance only: there the farther foot would cross in front
      // of the support foot, where the legs tangle; behind it, the paper's
      // crossover goes round the support heel, which has room.
      if ((offset > half || offset < -half) && from_mid.dot(forward) > 0) {
        const Side near = offset > 0 ? Side::kLeft : Side::kRight;
        return last_swing && *last_swing == near ? Other(near) : near;
      }
    }
  }
  // Sec. III-A: the foot farther from the target stepping point.
  return (left - target).norm() > (right - target).norm() ? Side::kLeft : Side::kRight;
}

bool TrailingFoot(const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                  const Eigen::Vector2d& com_velocity, double margin, Side* trailing) {
  const double speed = com_velocity.norm();
  if (speed <= kTrailingMinSpeed) return false;
  const Eigen::Vector2d u = com_velocity / speed;
  const double l = left.dot(u), r = right.dot(u);
  if (std::abs(l - r) <= margin) return false;
  *trailing = l < r ? Side::kLeft : Side::kRight;
  return true;
}

namespace {

double Cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
Eigen::Vector2d ClosestOnSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                 const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return a + t * ab;
}
}  // namespace

bool AvoidFootCollision(const Eigen::Vector2d& swing, const Eigen::Vector2d& support, double l0,
                        double ld, Eigen::Vector2d* s_des, const Eigen::Vector2d* side) {
  const Eigen::Vector2d axis = support - swing;
  if (axis.norm() < 1e-9 || l0 <= 0 || ld <= 0) return false;
  const Eigen::Vector2d u = axis.normalized();
  const Eigen::Vector2d n(-u.y(), u.x());
  const std::array<Eigen::Vector2d, 3> tri = {support + l0 * n, support - l0 * n, support + ld * u};
  // Inside if on the same side of all three edges.
  const double s0 = Cross2(tri[1] - tri[0], *s_des - tri[0]);
  const double s1 = Cross2(tri[2] - tri[1], *s_des - tri[1]);
  const double s2 = Cross2(tri[0] - tri[2], *s_des - tri[2]);
  const bool inside = (s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0);
  if (!inside) return false;
  // Nearest point on the boundary, ignoring the base (behind it is the swing
  // foot's own side, where the foot would strike the support foot's heel/toe).
  Eigen::Vector2d best = ClosestOnSegment(*s_des, tri[1], tri[2]);
  const Eigen::Vector2d other = ClosestOnSegment(*s_des, tri[2], tri[0]);
  if (side) {
    // The edge whose middle lies further toward `side`.
    if ((tri[0] - tri[1]).dot(*side) > 0) best = other;
  } else if ((other - *s_des).squaredNorm() < (best - *s_des).squaredNorm()) {
    best = other;
  }
  *s_des = best;
  return true;
}

Eigen::Vector2d RearCrossoverSide(const Eigen::Vector2d& swing, const Eigen::Vector2d& support,
                                  const Eigen::Vector2d& forward, const Eigen::Vector2d& own_side) {
  const Eigen::Vector2d behind = -forward.normalized();
  const bool swing_behind = (swing - support).dot(behind) > 0;
  return swing_behind ? Eigen::Vector2d(behind - own_side.normalized()) : behind;
}

namespace {
// Does the segment a-b pass through the open box |x| < hx, |y| < hy?
bool SegmentCrossesBox(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double hx, double hy) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  const double lo[2] = {-hx, -hy}, hi[2] = {hx, hy};
  for (int i = 0; i < 2; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (a[i] <= lo[i] || a[i] >= hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - a[i]) / d[i], tb = (hi[i] - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 >= t1) return false;
  }
  return true;
}
}  // namespace

bool DetourAroundSupport(const Eigen::Vector2d& swing, const Eigen::Vector2d& target,
                         const Eigen::Vector2d& support, const Eigen::Vector2d& support_forward,
                         const Eigen::Vector2d& half_size, double lookahead, Eigen::Vector2d* via) {
  const double fn = support_forward.norm();
  if (fn < 1e-9 || half_size.minCoeff() <= 0) return false;
  const Eigen::Vector2d ex = support_forward / fn, ey(-ex.y(), ex.x());
  auto local = [&](const Eigen::Vector2d& w) {
    return Eigen::Vector2d((w - support).dot(ex), (w - support).dot(ey));
  };
  const Eigen::Vector2d p = local(swing), t = local(target);
  const double hx = half_size.x(), hy = half_size.y();
  // Paths are tested against a box a centimetre smaller than the one whose
  // corners they run through, so a foot at a corner is free to go on.
  constexpr double kSlack = 0.01;
  const double cx = hx - kSlack, cy = hy - kSlack;
  if (std::abs(t.x()) < cx && std::abs(t.y()) < cy) return false;  // target itself too close
  if (!SegmentCrossesBox(p, t, cx, cy)) return false;
  Eigen::Vector2d best_local;
  if (std::abs(p.x()) < cx && std::abs(p.y()) < cy) {
    // Already too close: straight out across the nearer long side.
    best_local = Eigen::Vector2d(p.x(), p.y() >= 0 ? hy : -hy);
  } else {
    // Shortest path around the box through one corner or two adjacent ones.
    const std::array<Eigen::Vector2d, 4> c = {Eigen::Vector2d(hx, hy), Eigen::Vector2d(hx, -hy),
                                              Eigen::Vector2d(-hx, -hy), Eigen::Vector2d(-hx, hy)};
    double best = 1e18;
    for (int i = 0; i < 4; ++i) {
      if (SegmentCrossesBox(p, c[i], cx, cy)) continue;
      double cost = 1e18;
      if (!SegmentCrossesBox(c[i], t, cx, cy)) cost = (c[i] - t).norm();
      for (int j : {(i + 1) % 4, (i + 3) % 4})
        if (!SegmentCrossesBox(c[j], t, cx, cy))
          cost = std::min(cost, (c[i] - c[j]).norm() + (c[j] - t).norm());
      cost += (p - c[i]).norm();
      if (cost < best) {
        best = cost;
        best_local = c[i];
      }
    }
    if (best >= 1e18) return false;
    // Aimed past the corner along the line to it, if that stays clear of the
    // box, so a foot following it does not slow down on its way round.
    const Eigen::Vector2d to = best_local - p;
    const double dist = to.norm();
    if (dist > 1e-9 && dist < lookahead) {
      const Eigen::Vector2d past = p + lookahead / dist * to;
      if (!SegmentCrossesBox(p, past, cx, cy)) best_local = past;
    }
  }
  *via = support + best_local.x() * ex + best_local.y() * ey;
  return true;
}

KeepOut SupportKeepOut(const FootModel& support, const FootModel& swing, double clearance) {
  KeepOut box;
  box.back = -(0.5 * (support.length + swing.length) + clearance);
  // The foot body's origin (the ankle) from the sole centre, along the sole's axes.
  const Eigen::Vector3d ankle = -support.sole_offset();
  box.front = ankle.x() + support.shank_radius + 0.5 * swing.length + clearance;
  box.half_width = 0.5 * (support.width + swing.width) + clearance;
  box.height = ankle.z() + clearance;
  return box;
}

bool ClearOfSupportSole(const Eigen::Vector2d& swing, const Eigen::Vector2d& support,
                        const Eigen::Vector2d& support_forward, const FootModel& support_foot,
                        const FootModel& swing_foot, double clearance, Eigen::Vector2d* spot) {
  const Eigen::Vector2d ex = support_forward.normalized(), ey(-ex.y(), ex.x());
  double gx = (swing - support).dot(ex), gy = (swing - support).dot(ey);
  const double hx = 0.5 * (support_foot.length + swing_foot.length);
  const double hy = 0.5 * (support_foot.width + swing_foot.width);
  *spot = swing;
  if (std::abs(gx) >= hx || std::abs(gy) >= hy) return true;
  // Out across the nearer edge.
  if (hy - std::abs(gy) < hx - std::abs(gx))
    gy = std::copysign(hy + clearance, gy);
  else
    gx = std::copysign(hx + clearance, gx);
  *spot = support + gx * ex + gy * ey;
  return false;
}

Eigen::Vector3d ProjectStepTarget(const Eigen::Vector3d& com, const Eigen::Vector3d& s_des,
                                  double L) {
  const Eigen::Vector3d dir = s_des - com;
  const double norm = dir.norm();
  if (norm < 1e-9) return s_des;
  return com + L * dir / norm;
}

Eigen::Vector3d LandingAim(const Eigen::Vector3d& foot, const Eigen::Vector2d& spot, double ground,
                           double target_z) {
  const Eigen::Vector3d on_ground(spot.x(), spot.y(), ground);
  const double height = foot.z() - ground;
  if (target_z >= ground || height < kGroundContactHeight)
    return Eigen::Vector3d(spot.x(), spot.y(), target_z);
  // On the line from the foot through the spot, at the target's depth.
  return foot + (foot.z() - target_z) / height * (on_ground - foot);
}

SwingPoint TimedSwing(const Eigen::Vector2d& foot, const Eigen::Vector2d& foot_velocity,
                      const Eigen::Vector2d& target, double ground, double height, double duration,
                      double elapsed) {
  SwingPoint p;
  const double tau = std::clamp(elapsed / duration, 0.0, 1.0);
  const bool moving = elapsed > 0 && elapsed < duration;
  // Up: 16 h u² of u = τ (1 - τ), at rest at both ends.
  const double u = tau * (1 - tau), du = 1 - 2 * tau;
  p.position << foot, ground + 16 * height * u * u;
  p.velocity << foot_velocity, moving ? 32 * height * u * du / duration : 0.0;
  // Across: to rest over the target by kArrival of the swing, along a cubic.
  const double t = std::max(kArrival * duration - elapsed, kMinTimeToGo * duration);
  p.acceleration << 6 * (target - foot) / (t * t) - 4 * foot_velocity / t,
      moving ? 32 * height * (du * du - 2 * u) / (duration * duration) : 0.0;
  return p;
}

Eigen::Vector2d PredictedCapturePoint(const Eigen::Vector2d& capture_point,
                                      const Eigen::Vector2d& cop, double omega, double time) {
  return cop + std::exp(omega * time) * (capture_point - cop);
}

}  // namespace mstep

#include "mstep/balance.h"

#include <algorithm>
#include <cmath>

namespace mstep {

namespace {
double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
}  // namespace

bool SupportPolygon::Contains(const Eigen::Vector2d& p, double scale) const {
  if (size < 3) return false;
  for (int i = 0; i < size; ++i) {
    const Eigen::Vector2d a = centroid + scale * (vertices[i] - centroid);
    const Eigen::Vector2d b = centroid + scale * (vertices[(i + 1) % size] - centroid);
    if (Cross(b - a, p - a) < 0) return false;
  }
  return true;
}

SupportPolygon ComputeSupportPolygon(const RobotState& s, const std::array<bool, 2>& support) {
  std::array<Eigen::Vector2d, 8> pts;
  int n = 0;
  for (int side = 0; side < 2; ++side)
    if (support[side])
      for (const auto& c : s.feet[side].corners) pts[n++] = c.head<2>();
  SupportPolygon poly;
  if (n == 0) return poly;
  // Andrew's monotone chain on at most 8 points. (GCC 12 warns, wrongly, that
  // std::sort on part of a fixed-size array reads past its end.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
  std::sort(pts.begin(), pts.begin() + n, [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
  std::array<Eigen::Vector2d, 16> hull;
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && Cross(hull[k - 1] - hull[k - 2], pts[i] - hull[k - 2]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (int i = n - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && Cross(hull[k - 1] - hull[k - 2], pts[i] - hull[k - 2]) <= 0) --k;
    hull[k++] = pts[i];
  }
  poly.size = std::min(k - 1, 8);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int i = 0; i < poly.size; ++i) {
    poly.vertices[i] = hull[i];
    sum += hull[i];
  }
  poly.centroid = sum / std::max(poly.size, 1);
  return poly;
}

Eigen::Vector2d CopOfMomentumRate(const Eigen::Vector3d& com, const Eigen::Vector3d& ldot,
                                  const Eigen::Vector3d& kdot, double mass, double gravity,
                                  double ground_z) {
  const double fz = std::max(ldot.z() + mass * gravity, 1e-3 * mass * gravity);
  const double h = com.z() - ground_z;
  return {com.x() - (h * ldot.x() + kdot.y()) / fz, com.y() + (kdot.x() - h * ldot.y()) / fz};
}

Eigen::Vector2d DesiredCop(const RobotState& s, double mass, double gravity, double ground_z,
                           const IndicatorGains& gains) {
  return CopOfMomentumRate(s.com, -gains.d_l * s.l, -gains.d_k * s.k, mass, gravity, ground_z);
}

Eigen::Vector2d CapturePoint(const RobotState& s, double gravity, double ground_z) {
  const double h = std::max(s.com.z() - ground_z, 1e-3);
  return s.com.head<2>() + std::sqrt(h / gravity) * s.com_vel.head<2>();
}

Eigen::Vector3d DesiredLinearMomentumRate(const MomentumGains& g, double mass,
                                          const Eigen::Vector3d& r_Gd, const RobotState& s,
                                          const Eigen::Vector3d& l_d) {
  return mass * g.gamma_lp.cwiseProduct(r_Gd - s.com) + g.gamma_ld.cwiseProduct(l_d - s.l);
}

Eigen::Vector3d DesiredAngularMomentumRate(const MomentumGains& g, const RobotState& s,
                                           const Eigen::Vector3d& k_d) {
  return g.gamma_kd.cwiseProduct(k_d - s.k);
}

Eigen::Vector3d MidFeetCom(const RobotState& s, double height) {
  const Eigen::Vector3d mid = 0.5 * (s.feet[0].position + s.feet[1].position);
  return {mid.x(), mid.y(), height};
}

double StanceComHeight(const RobotModel& robot, const RobotState& s) {
  // Feet moved apart from the default stance by e: each leg then spans e/2
  // more, which it reaches only with the hips lower: h = sqrt(h_s² - (e/2)²).
  // Held at the standing height instead, a split stance would ask for
  // straight knees, and the robot would raise its arms to lift its CoM.
  const Eigen::Vector2d stance = (s.feet[0].position - s.feet[1].position).head<2>();
  const double e = (stance - robot.default_stance).norm();
  const double hs = robot.standing_hip_height;
  const double drop = hs - std::sqrt(std::max(hs * hs - 0.25 * e * e, 0.0));
  return robot.standing_com_height - drop;
}

Eigen::Vector3d UprightAngularMomentum(const RobotModel& robot, const RobotState& s,
                                       const MomentumGains& g) {
  Eigen::Vector3d k_d = Eigen::Vector3d::Zero();
  if (g.upright_rate <= 0) return k_d;
  // k = A q̇, with q̇ the upper body's joints moving toward their default pose.
  // Not a waist's (a pelvis above it, as dm_control's humanoid's torso): with
  // the pelvis held, turning it back swings the legs, and with the legs held
  // it turns the trunk toward the body the legs hang from, which nothing holds
  // upright. The pelvis's own upright term turns the trunk; the pose task
  // holds the waist.
  for (int j : robot.upper_body_dofs)
    if (!std::binary_search(robot.waist_dofs.begin(), robot.waist_dofs.end(), j))
      k_d += s.A.col(j).tail<3>() * (g.upright_rate * s.pose_error[j]);
  return k_d;
}

Eigen::Vector3d PelvisUprightAngularMomentum(const RobotModel& robot, const RobotState& s,
                                             const MomentumGains& g) {
  if (g.upright_rate <= 0) return Eigen::Vector3d::Zero();
  // ω turns the pelvis's up axis back to vertical, about a horizontal axis,
  // at upright_rate times the tilt.
  const Eigen::Vector3d up = s.pelvis_rotation * robot.pelvis_up;
  Eigen::Vector3d omega = up.cross(Eigen::Vector3d::UnitZ());
  const double sin_tilt = omega.norm();
  if (sin_tilt < 1e-12) return Eigen::Vector3d::Zero();
  const double tilt = std::atan2(sin_tilt, up.z());
  omega *= g.upright_rate * tilt / sin_tilt;
  return s.upper_body_turn * omega;
}

MomentumInputs PosturalBalance(const RobotModel& robot, const RobotState& s,
                               const ControllerConfig& config, Priority priority) {
  MomentumInputs in;
  const Eigen::Vector3d r_Gd = MidFeetCom(s, StanceComHeight(robot, s));
  in.ldot_d =
      DesiredLinearMomentumRate(config.momentum, robot.mass, r_Gd, s, Eigen::Vector3d::Zero());
  in.kdot_d =
      DesiredAngularMomentumRate(config.momentum, s,
                                 UprightAngularMomentum(robot, s, config.momentum) +
                                     PelvisUprightAngularMomentum(robot, s, config.momentum));
  in.priority = priority;
  in.support = {true, true};
  in.has_swing = false;
  return in;
}

}  // namespace mstep

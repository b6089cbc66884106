// Postural balance (eq. 1-2) and the quantities the higher-level controller
// decides with: the support polygon and the desired-CoP indicators (eq. 7-10).
#pragma once

#include <Eigen/Core>
#include <array>

#include "mstep/config.h"
#include "mstep/momentum_controller.h"
#include "mstep/robot.h"

namespace mstep {

// Convex hull of the support soles' corners, on the ground plane.
struct SupportPolygon {
  std::array<Eigen::Vector2d, 8> vertices;  // counter-clockwise
  int size = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();

  // Whether p is inside the polygon scaled by `scale` about its centroid.
  bool Contains(const Eigen::Vector2d& p, double scale = 1.0) const;
};

SupportPolygon ComputeSupportPolygon(const RobotState& s, const std::array<bool, 2>& support);

// CoP of the momentum rate (l̇, k̇) on the ground at height ground_z
// (eq. 7-8 in z-up form).
Eigen::Vector2d CopOfMomentumRate(const Eigen::Vector3d& com, const Eigen::Vector3d& ldot,
                                  const Eigen::Vector3d& kdot, double mass, double gravity,
                                  double ground_z);

// Desired CoP, eq. (9)-(10): the CoP of l̇ = -d_l l, k̇ = -d_k k.
Eigen::Vector2d DesiredCop(const RobotState& s, double mass, double gravity, double ground_z,
                           const IndicatorGains& gains);

// The (instantaneous) capture point of Pratt et al.: where the CoM, as a
// linear inverted pendulum of its height above ground_z, comes to rest over a
// point foot, ξ = r_G + ṙ_G / ω with ω = √(g / h); horizontal.
Eigen::Vector2d CapturePoint(const RobotState& s, double gravity, double ground_z);

// Eq. (1): l̇_d = Γ_lp m (r_Gd - r_G) + Γ_ld (l_d - l).
Eigen::Vector3d DesiredLinearMomentumRate(const MomentumGains& g, double mass,
                                          const Eigen::Vector3d& r_Gd, const RobotState& s,
                                          const Eigen::Vector3d& l_d);

// Eq. (2): k̇_d = Γ_kd (k_d - k).
Eigen::Vector3d DesiredAngularMomentumRate(const MomentumGains& g, const RobotState& s,
                                           const Eigen::Vector3d& k_d);

// r*_Gd: over the middle of the two soles, at the given height.
Eigen::Vector3d MidFeetCom(const RobotState& s, double height);

// The CoM height postural balance holds on the current stance: the standing
// height, lowered as the feet move apart so the legs can reach.
double StanceComHeight(const RobotModel& robot, const RobotState& s);

// k_d for postural balance: the angular momentum of the upper body's joints
// moving toward the default pose at g.upright_rate (zero when that is 0).
Eigen::Vector3d UprightAngularMomentum(const RobotModel& robot, const RobotState& s,
                                       const MomentumGains& g);

// ... and of the upper body (the pelvis and everything above it) turning as
// one about the pelvis, back to upright at g.upright_rate: postural balance
// adds it, so a pelvis tilted on its hips (a trunk without a waist joint
// bent, say) straightens too (zero when upright_rate is 0).
Eigen::Vector3d PelvisUprightAngularMomentum(const RobotModel& robot, const RobotState& s,
                                             const MomentumGains& g);

// Postural balance: eq. (1)-(2) with l_d = 0; k_d the upper body and the
// pelvis turning back upright (0 with upright_rate 0, the paper's k_d); r_Gd
// over the middle of the feet at the CoM height the legs reach on the stance
// (StanceComHeight: the standing height unless the feet are apart); both
// feet support.
MomentumInputs PosturalBalance(const RobotModel& robot, const RobotState& s,
                               const ControllerConfig& config, Priority priority);

}  // namespace mstep

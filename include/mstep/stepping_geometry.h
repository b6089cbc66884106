// The stepping geometry (Sec. III-A to III-D and beyond): which foot swings,
// the collision-avoidance triangle, the swing foot's way round the support
// foot, where a sole over the support foot is planted, and s_proj. Pure
// functions of positions and the feet's sizes, each with its unit tests.
#pragma once

#include <Eigen/Core>

#include "mstep/config.h"
#include "mstep/robot.h"

namespace mstep {

// The robot's own lengths that the stepping gains are given in.
struct RobotLengths {
  double stance_width = 0.0;  // between the soles' centres, standing (m)
  double leg_length = 0.0;    // hip joint to sole, straight (m)
  double sole_length = 0.0;   // the shorter of the two soles (m)
};
RobotLengths LengthsOf(const RobotModel& robot);

// The stepping controller's lengths in metres, for a robot of these lengths:
// each gain of SteppingConfig that is a length times its unit.
struct StepLengths {
  double alpha = 0.0;            // × w/2 (eq. 4)
  double lift_clearance = 0.0;   // × L_leg
  double landing_depth = 0.0;    // × L_leg
  double touchdown_depth = 0.0;  // × L_leg
  double swing_height = 0.0;     // × L_leg
  double l0 = 0.0;               // × w (Sec. III-D)
  double ld = 0.0;               // × L_leg
  double swing_clearance = 0.0;  // × sole length
  double max_step_length = 0.0;  // × L_leg
  double min_step_width = 0.0;   // × w
  double crossover_depth = 0.0;  // × w
  double crossover_reach = 0.0;  // × w
  // Half the sole length: feet closer than this along the CoM's motion are
  // level (TrailingFoot).
  double foot_margin = 0.0;
};
StepLengths ScaleStepLengths(const SteppingConfig& c, const RobotLengths& robot);

// How far ahead of the swing foot a detour aims while going round a corner (m).
inline constexpr double kDetourLookahead = 0.1;

// Which foot swings toward `target` (the target indicator, at the
// preparatory phase's start): the farther one (Sec. III-A), or with
// side_step, for a target beside the stance beyond a foot, that foot (a side
// step) -- unless it was `last_swing` (the step just taken), when the other
// follows it.
Side ChooseSwingFoot(const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                     const Eigen::Vector2d& target, bool side_step,
                     const Side* last_swing = nullptr);

// The trailing foot: of two feet moving with the CoM at `com_velocity`, the
// one behind along it, if the CoM moves (faster than kTrailingMinSpeed) and
// the feet are more than `margin` apart along it. Returns false, leaving
// `trailing` alone, otherwise. Swung instead of the paper's farther foot, it
// keeps the foot ahead, which the CoM moves over, on the ground.
inline constexpr double kTrailingMinSpeed = 0.1;  // m/s
bool TrailingFoot(const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                  const Eigen::Vector2d& com_velocity, double margin, Side* trailing);

// Collision avoidance (Sec. III-D): moves s_des out of the isosceles
// triangle with base 2 L_0 at the support foot's centre, height L_d along the
// line from the swing foot's ground point through it, to the nearest point
// of its two long edges or, given `side`, to the nearest point of the edge
// that lies toward `side` (a direction in the ground plane). The paper moves
// s_des to the nearest point outside the triangle, its base included; mstep
// never moves it back across the base, toward the swing foot.
// Returns true if moved.
bool AvoidFootCollision(const Eigen::Vector2d& swing, const Eigen::Vector2d& support, double l0,
                        double ld, Eigen::Vector2d* s_des, const Eigen::Vector2d* side = nullptr);

// The `side` by which a crossover behind the support foot leaves the
// triangle (`forward`: the support sole's heading; `own_side`: from the
// support foot toward the swing foot's side, both in the ground plane).
// The triangle turns with the swing foot: with the swing foot beside or
// ahead of the support foot, its long edges lie in front and behind, and
// the side is behind. Once the swing foot has gone round behind the heel,
// they lie across and on its own side, where "behind" alone cannot tell them
// apart and the target flips between them with every millimetre the foot
// moves; the side is then behind and across, which picks the one across.
Eigen::Vector2d RearCrossoverSide(const Eigen::Vector2d& swing, const Eigen::Vector2d& support,
                                  const Eigen::Vector2d& forward, const Eigen::Vector2d& own_side);

// The swing foot's path around the support foot (extends Sec. III-D): the
// swing sole's centre keeps out of a box about the support sole's centre,
// aligned with its heading, of half extents `half_size` (the sole's length
// and width plus a clearance: inside it the two soles would overlap). If the
// straight line from the swing foot to its target crosses the box, `via` is
// set to the corner of the box on the shortest way round (or, if the corner
// is nearer than `lookahead`, to the point `lookahead` from the swing foot on
// the line through it, when that line stays clear of the box), and true
// returned.
bool DetourAroundSupport(const Eigen::Vector2d& swing, const Eigen::Vector2d& target,
                         const Eigen::Vector2d& support, const Eigen::Vector2d& support_forward,
                         const Eigen::Vector2d& half_size, double lookahead, Eigen::Vector2d* via);

// Where the swing sole's centre keeps out of, about the support sole's centre
// and along its heading, both soles heading the same way (extends Sec.
// III-D). Behind and beside the support foot: where the soles would overlap.
// In front: where the swing sole would hit the support shank, for in front of
// the shank it passes over the support toes, its sole `height` above the
// support sole's (the ankle's height). Each edge is `clearance` further out.
struct KeepOut {
  double back = 0.0, front = 0.0;  // along the support foot's x (m; back < 0 < front)
  double half_width = 0.0;         // to either side (m)
  double height = 0.0;             // above the support sole, passing over it (m)
};
KeepOut SupportKeepOut(const FootModel& support, const FootModel& swing, double clearance);

// Whether a swing sole centred at `swing` is clear of the support sole (the
// two would not overlap, both heading along `support_forward`). If not,
// `spot` is where it is clear: straight out across the support sole's nearer
// edge, `clearance` beyond; if so, `spot` is `swing`.
bool ClearOfSupportSole(const Eigen::Vector2d& swing, const Eigen::Vector2d& support,
                        const Eigen::Vector2d& support_forward, const FootModel& support_foot,
                        const FootModel& swing_foot, double clearance, Eigen::Vector2d* spot);

// s_proj (Fig. 6): the point at distance L from the CoM toward s_des.
Eigen::Vector3d ProjectStepTarget(const Eigen::Vector3d& com, const Eigen::Vector3d& s_des,
                                  double L);

// The landing aim: a foot at `foot` moving straight at a target below the
// ground (at height `target_z`: s_proj, when L exceeds the reach to s_des)
// meets the ground short of it, by the fraction of the way that its height
// above the ground (`ground`) is of its whole drop. The aim returned lies as
// deep, on the line from the foot through `spot` on the ground, so that the
// foot meets the ground at `spot` and as soon. A target on or above the
// ground, or a foot within kGroundContactHeight of it, is aimed at as given.
inline constexpr double kGroundContactHeight = 1e-3;  // m
Eigen::Vector3d LandingAim(const Eigen::Vector3d& foot, const Eigen::Vector2d& spot, double ground,
                           double target_z);

// Capture-point stepping's timed swing (swing_timing: timed), the comparison
// to the paper's trajectory-free one: touchdown `duration` after lift-off, on
// the ground at height `ground`. Up and down, the planned rise 16 h u² of
// u = τ (1 - τ), τ = elapsed / duration: `height` at mid-swing, at rest at
// either end. Across, time to go: the acceleration that brings the foot, at
// `foot` moving at `foot_velocity`, to rest over `target` by kArrival of the
// swing (it comes down the last few centimetres onto it), along a cubic,
// a = 6 (target - x) / t² - 4 v / t with t the time left (at least
// kMinTimeToGo of the swing), so that a target still moving with the push
// is met on time. The position and velocity returned are the plan's height
// over the foot where it is, moving as it does: across, only the acceleration
// steers.
inline constexpr double kArrival = 0.8;
inline constexpr double kMinTimeToGo = 0.1;
struct SwingPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
};
SwingPoint TimedSwing(const Eigen::Vector2d& foot, const Eigen::Vector2d& foot_velocity,
                      const Eigen::Vector2d& target, double ground, double height, double duration,
                      double elapsed);

// Where the capture point ξ will be `time` from now, the CoM a linear
// inverted pendulum of natural frequency ω = √(g / h) on a CoP held at `cop`:
// ξ(t) = cop + (ξ - cop) e^{ω t} (it runs away from the CoP).
Eigen::Vector2d PredictedCapturePoint(const Eigen::Vector2d& capture_point,
                                      const Eigen::Vector2d& cop, double omega, double time);

}  // namespace mstep

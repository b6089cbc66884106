// The stepping geometry: which foot swings, the collision-avoidance triangle,
// the swing foot's way round the support foot, the keep-out box, where a sole
// over the support foot is planted, and s_proj.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "mstep/stepping_geometry.h"
#include "test_util.h"

namespace mstep {
namespace {

TEST(SwingFoot, ThePapersFartherFootOrASideStepAheadOfTheStance) {
  const Eigen::Vector2d left(0, 0.09), right(0, -0.09);
  // The paper: the foot farther from the target swings, crossing over for a
  // target beside the stance.
  EXPECT_EQ(ChooseSwingFoot(left, right, {0.1, 0.3}, false), Side::kRight);
  EXPECT_EQ(ChooseSwingFoot(left, right, {0.3, 0.02}, false), Side::kRight);
  EXPECT_EQ(ChooseSwingFoot(left, right, {0.3, -0.02}, false), Side::kLeft);
  // Side steps: a target ahead and beyond the left foot, the left foot steps out.
  EXPECT_EQ(ChooseSwingFoot(left, right, {0.1, 0.3}, true), Side::kLeft);
  EXPECT_EQ(ChooseSwingFoot(left, right, {0.1, -0.3}, true), Side::kRight);
  // ... unless it has just done so: then the right foot follows.
  const Side last = Side::kLeft;
  EXPECT_EQ(ChooseSwingFoot(left, right, {0.1, 0.3}, true, &last), Side::kRight);
  // Behind the stance, or within it, the paper's rule (a rear crossover has room).
  EXPECT_EQ(ChooseSwingFoot(left, right, {-0.1, 0.3}, true), Side::kRight);
  EXPECT_EQ(ChooseSwingFoot(left, right, {0.3, 0.02}, true), Side::kRight);
  // The stance turned: its own axes (the feet side by side along x, facing -y).
  EXPECT_EQ(ChooseSwingFoot({0.09, 0}, {-0.09, 0}, {0.3, -0.1}, true), Side::kLeft);
}

TEST(SwingFoot, TheTrailingFootAlongTheCoMsMotion) {
  // The right foot a step ahead of the left.
  const Eigen::Vector2d left(0.0, 0.09), right(0.3, -0.09);
  Side s = Side::kRight;
  ASSERT_TRUE(TrailingFoot(left, right, {0.5, 0.0}, 0.11, &s));
  EXPECT_EQ(s, Side::kLeft);  // moving forward: the rear, left foot
  ASSERT_TRUE(TrailingFoot(left, right, {-0.5, 0.1}, 0.11, &s));
  EXPECT_EQ(s, Side::kRight);  // moving back: the right foot is behind
  // Sideways motion, the feet side by side across it: the one behind.
  ASSERT_TRUE(TrailingFoot({0, 0.09}, {0, -0.09}, {0, 0.4}, 0.11, &s));
  EXPECT_EQ(s, Side::kRight);
  // Undecided: too slow, or the feet level along the motion; s untouched.
  s = Side::kRight;
  EXPECT_FALSE(TrailingFoot(left, right, {0.05, 0.0}, 0.11, &s));
  EXPECT_FALSE(TrailingFoot({0, 0.09}, {0.05, -0.09}, {0.5, 0.0}, 0.11, &s));
  EXPECT_EQ(s, Side::kRight);
}

TEST(CollisionAvoidance, MovesTargetsOutOfTheTriangleOnly) {
  // Swing foot at the right (y = -0.2), support at the origin; triangle
  // pointing left (+y) with half base 0.1 and height 0.3.
  const Eigen::Vector2d swing(0, -0.2), support(0, 0);
  Eigen::Vector2d s(0.0, 0.15);  // straight across: inside
  EXPECT_TRUE(AvoidFootCollision(swing, support, 0.1, 0.3, &s));
  // Now on the boundary: on a side edge, not the base.
  const double edge = std::abs(s.x()) - 0.1 * (1 - s.y() / 0.3);
  EXPECT_NEAR(edge, 0.0, 1e-9);
  EXPECT_GT(s.y(), 0.0);
  Eigen::Vector2d far(0.3, 0.15);  // ahead: outside, untouched
  EXPECT_FALSE(AvoidFootCollision(swing, support, 0.1, 0.3, &far));
  EXPECT_EQ(far, Eigen::Vector2d(0.3, 0.15));
  Eigen::Vector2d beyond(0.0, 0.35);  // past the apex: outside
  EXPECT_FALSE(AvoidFootCollision(swing, support, 0.1, 0.3, &beyond));
  Eigen::Vector2d ahead(0.05, 0.05);  // inside, nearer the front edge: moves forward
  EXPECT_TRUE(AvoidFootCollision(swing, support, 0.1, 0.3, &ahead));
  EXPECT_GT(ahead.x(), 0.05);
}

TEST(CollisionAvoidance, CanLeaveByTheEdgeOnAGivenSide) {
  // The same triangle; a target inside it, nearer its front edge, sent out
  // by the rear edge (behind: -x), onto that edge and no further than needed.
  const Eigen::Vector2d swing(0, -0.2), support(0, 0), behind(-1, 0), ahead_dir(1, 0);
  Eigen::Vector2d s(0.02, 0.1);
  ASSERT_TRUE(AvoidFootCollision(swing, support, 0.1, 0.3, &s, &behind));
  EXPECT_LT(s.x(), 0.0);
  EXPECT_NEAR(-s.x() - 0.1 * (1 - s.y() / 0.3), 0.0, 1e-9);  // on the rear edge
  // Its nearest point: the rear edge's normal through the target.
  const Eigen::Vector2d edge = Eigen::Vector2d(0, 0.3) - Eigen::Vector2d(-0.1, 0);
  EXPECT_NEAR((s - Eigen::Vector2d(0.02, 0.1)).dot(edge), 0.0, 1e-9);
  // Asked for the front, the same target leaves by the front edge, as the
  // paper's nearest-edge rule does.
  Eigen::Vector2d f(0.02, 0.1), nearest(0.02, 0.1);
  ASSERT_TRUE(AvoidFootCollision(swing, support, 0.1, 0.3, &f, &ahead_dir));
  ASSERT_TRUE(AvoidFootCollision(swing, support, 0.1, 0.3, &nearest));
  EXPECT_GT(f.x(), 0.0);
  EXPECT_LT((f - nearest).norm(), 1e-12);
  // Outside the triangle nothing moves, whatever the side.
  Eigen::Vector2d out(0.3, 0.15);
  EXPECT_FALSE(AvoidFootCollision(swing, support, 0.1, 0.3, &out, &behind));
}

TEST(CollisionAvoidance, ARearCrossoverKeepsItsWayOutWhenTheFootIsBehindTheHeel) {
  // Left foot supporting at the origin, heading +x; the right foot crosses
  // over behind it to a target on the left. Beside or ahead of the support
  // foot, the way out is the rear edge: "behind".
  const Eigen::Vector2d support(0, 0), forward(1, 0), own_side(0, -1), behind(-1, 0);
  const double l0 = 0.24, ld = 0.77;
  for (const Eigen::Vector2d& swing : {Eigen::Vector2d(0, -0.18), Eigen::Vector2d(0.1, -0.18)})
    EXPECT_LT((RearCrossoverSide(swing, support, forward, own_side) - behind).norm(), 1e-12);
  Eigen::Vector2d beside(0.05, 0.2);
  const Eigen::Vector2d beside_way =
      RearCrossoverSide(Eigen::Vector2d(0, -0.18), support, forward, own_side);
  ASSERT_TRUE(AvoidFootCollision(Eigen::Vector2d(0, -0.18), support, l0, ld, &beside, &beside_way));
  EXPECT_LT(beside.x(), 0.0);  // behind the support foot
  // With the swing foot gone round behind the heel, 1 mm either side of the
  // support foot's centre line: the target stays across (on the left), where
  // "behind" alone sends it to one side or the other with that millimetre.
  std::array<double, 2> behind_y{};
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d swing(-0.24, i == 0 ? -0.001 : 0.001);
    Eigen::Vector2d s(0.08, 0.2), b(0.08, 0.2);
    const Eigen::Vector2d way = RearCrossoverSide(swing, support, forward, own_side);
    ASSERT_TRUE(AvoidFootCollision(swing, support, l0, ld, &s, &way));
    EXPECT_GT(s.y(), 0.2) << i;  // out by the edge across, on the left
    ASSERT_TRUE(AvoidFootCollision(swing, support, l0, ld, &b, &behind));
    behind_y[i] = b.y();
  }
  EXPECT_LT(behind_y[0] * behind_y[1], 0.0);  // "behind" alone: one side, then the other
}

// Is a point strictly inside the box |x| < hx, |y| < hy about `c`, axis-aligned?
bool InsideBox(const Eigen::Vector2d& p, const Eigen::Vector2d& c, const Eigen::Vector2d& half) {
  return std::abs(p.x() - c.x()) < half.x() && std::abs(p.y() - c.y()) < half.y();
}

// Does the straight segment a-b pass through the box (sampled finely)?
bool PathEntersBox(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& half) {
  for (int i = 0; i <= 1000; ++i)
    if (InsideBox(a + (b - a) * (i / 1000.0), c, half)) return true;
  return false;
}

TEST(SwingDetour, LeavesAPathBesideTheSupportFootAlone) {
  // A forward step of the left foot 0.18 m beside the right foot: the soles
  // (0.22 x 0.09, 2 cm clearance) never overlap on the way.
  const Eigen::Vector2d support(0, -0.09), fwd(1, 0), half(0.24, 0.11);
  Eigen::Vector2d via;
  EXPECT_FALSE(DetourAroundSupport({0, 0.09}, {0.5, 0.09}, support, fwd, half, 0.0, &via));
  // Behind the support foot, going away from it.
  EXPECT_FALSE(DetourAroundSupport({0, 0.09}, {-0.4, 0.2}, support, fwd, half, 0.0, &via));
}

TEST(SwingDetour, SendsACrossoverRoundACornerOfTheSupportFoot) {
  // Right foot crossing to the left of the left foot, straight through it.
  const Eigen::Vector2d support(0, 0.09), fwd(1, 0), half(0.24, 0.11);
  const Eigen::Vector2d swing(0.05, -0.09), target(0.05, 0.35);
  ASSERT_TRUE(PathEntersBox(swing, target, support, half));
  Eigen::Vector2d via;
  ASSERT_TRUE(DetourAroundSupport(swing, target, support, fwd, half, 0.0, &via));
  // A corner of the box, reached without entering it; the nearer (front) side.
  EXPECT_NEAR(std::abs(via.x() - support.x()), half.x(), 1e-12);
  EXPECT_NEAR(std::abs(via.y() - support.y()), half.y(), 1e-12);
  EXPECT_GT(via.x(), support.x());
  const Eigen::Vector2d inner = half - Eigen::Vector2d::Constant(0.011);
  EXPECT_FALSE(PathEntersBox(swing, via, support, inner));
  // Following the detour, tick after tick, reaches the target without ever
  // putting the sole inside the box.
  Eigen::Vector2d p = swing;
  for (int i = 0; i < 400 && (p - target).norm() > 1e-3; ++i) {
    Eigen::Vector2d goal = target;
    if (DetourAroundSupport(p, target, support, fwd, half, 0.0, &via)) goal = via;
    const Eigen::Vector2d d = goal - p;
    p += d.norm() > 0.005 ? Eigen::Vector2d(0.005 * d.normalized()) : d;
    ASSERT_FALSE(InsideBox(p, support, inner)) << "step " << i << " at " << p.transpose();
  }
  EXPECT_LT((p - target).norm(), 1e-3);
}

TEST(SwingDetour, AimingPastTheCornerStaysClearOfTheSupportFoot) {
  // Near a corner, the aim is 0.1 m ahead on the line through it: a foot that
  // moves a fraction of the way to its aim each tick (as under a PD law) keeps
  // its speed round the corner, never entering the box, and arrives.
  const Eigen::Vector2d support(0, 0.09), fwd(1, 0), half(0.24, 0.11);
  const Eigen::Vector2d target(0.05, 0.35);
  const Eigen::Vector2d inner = half - Eigen::Vector2d::Constant(0.011);
  Eigen::Vector2d p(0.05, -0.09), via;
  bool aimed_past = false;
  int ticks = 0;
  for (; ticks < 2000 && (p - target).norm() > 1e-3; ++ticks) {
    Eigen::Vector2d goal = target;
    if (DetourAroundSupport(p, target, support, fwd, half, 0.1, &via)) {
      goal = via;
      const Eigen::Vector2d off = (via - support).cwiseAbs();
      const bool corner =
          std::abs(off.x() - half.x()) < 1e-9 && std::abs(off.y() - half.y()) < 1e-9;
      aimed_past |= !corner;
    }
    p += 0.05 * (goal - p);
    ASSERT_FALSE(InsideBox(p, support, inner)) << "tick " << ticks << " at " << p.transpose();
  }
  EXPECT_TRUE(aimed_past);
  EXPECT_LT((p - target).norm(), 1e-3);
}

TEST(SwingDetour, FollowsTheSupportFootsHeading) {
  // The same crossover, support foot turned 90 degrees: the box turns too.
  const Eigen::Vector2d support(0, 0), fwd(0, 1), half(0.24, 0.11);
  Eigen::Vector2d via;
  // Along the foot (its x is world y): a path 0.2 m to the side is clear ...
  EXPECT_FALSE(DetourAroundSupport({0.2, -0.5}, {0.2, 0.5}, support, fwd, half, 0.0, &via));
  // ... one 0.05 m to the side is not.
  ASSERT_TRUE(DetourAroundSupport({0.05, -0.5}, {0.05, 0.5}, support, fwd, half, 0.0, &via));
  EXPECT_NEAR(std::abs(via.x()), half.y(), 1e-12);
  EXPECT_NEAR(std::abs(via.y()), half.x(), 1e-12);
}

TEST(SwingDetour, TargetsTooCloseOrFeetAlreadyOverlappingAreHandled) {
  const Eigen::Vector2d support(0, 0), fwd(1, 0), half(0.24, 0.11);
  Eigen::Vector2d via;
  // A target on the support foot itself: nothing a detour can do.
  EXPECT_FALSE(DetourAroundSupport({0, -0.5}, {0.05, 0.0}, support, fwd, half, 0.0, &via));
  // A swing foot already overlapping heads straight out across the long side.
  ASSERT_TRUE(DetourAroundSupport({0.1, -0.05}, {0.1, 0.5}, support, fwd, half, 0.0, &via));
  EXPECT_EQ(via, Eigen::Vector2d(0.1, -half.y()));
}

// Distance between two axis-aligned rectangles (centre, half sizes); 0 if they overlap.
double RectangleGap(const Eigen::Vector2d& a, const Eigen::Vector2d& ha, const Eigen::Vector2d& b,
                    const Eigen::Vector2d& hb) {
  const Eigen::Vector2d d = ((a - b).cwiseAbs() - ha - hb).cwiseMax(0.0);
  return d.norm();
}
// Distance from a rectangle to a circle; 0 if they overlap.
double CircleGap(const Eigen::Vector2d& c, const Eigen::Vector2d& h, const Eigen::Vector2d& o,
                 double r) {
  const Eigen::Vector2d nearest = o.cwiseMax(c - h).cwiseMin(c + h);
  return std::max(0.0, (o - nearest).norm() - r);
}

// The keep-out box, checked by the geometry it stands for: a swing sole
// centred anywhere on its edge is `clear` away from the support sole (behind,
// beside) and from the support shank (in front, where it passes over the
// toes); a little inside the edge, it is not. Beside, a shank wider than the
// sole (the humanoid's: 5 cm radius, 4.5 cm half width) comes nearer by the
// difference.
TEST(SwingDetour, KeepOutKeepsTheSwingSoleClearOfTheSupportSoleAndShank) {
  for (const double radius : {0.03, 0.05}) {
    FootModel f;  // the humanoid's sole, its centre ahead of and below the ankle
    f.sole_center = Eigen::Vector3d(0.05, 0, -0.0585);
    f.length = 0.22;
    f.width = 0.09;
    f.shank_radius = radius;
    const double clear = 0.02;
    const KeepOut k = SupportKeepOut(f, f, clear);
    const Eigen::Vector2d h(f.length / 2, f.width / 2);  // both soles' half sizes
    const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
    const Eigen::Vector2d shank(-f.sole_center.x(), 0.0);  // the ankle, from the sole centre
    auto sole_gap = [&](const Eigen::Vector2d& c) { return RectangleGap(c, h, zero, h); };
    auto shank_gap = [&](const Eigen::Vector2d& c) { return CircleGap(c, h, shank, radius); };
    // A shank wider than the sole comes that much nearer a sole beside it.
    const double wider = std::max(0.0, radius - f.width / 2);
    for (int i = 0; i <= 40; ++i) {
      const double y = -k.half_width + 2 * k.half_width * i / 40.0;
      const double x = k.back + (k.front - k.back) * i / 40.0;
      // Behind: clear of the support sole, and so of the shank above it.
      EXPECT_GE(sole_gap({k.back, y}), clear - 1e-9) << "behind, y " << y;
      // Beside: clear of the sole; of the shank, but for its extra width.
      for (const double side : {-1.0, 1.0}) {
        EXPECT_GE(sole_gap({x, side * k.half_width}), clear - 1e-9) << "beside, x " << x;
        EXPECT_GE(shank_gap({x, side * k.half_width}), clear - wider - 1e-9) << "beside, x " << x;
      }
      // In front: clear of the shank; where the footprints overlap, the sole
      // passes over the toes (lifted, below).
      EXPECT_GE(shank_gap({k.front, y}), clear - 1e-9) << "in front, y " << y;
    }
    EXPECT_EQ(sole_gap({k.front, 0}), 0.0);  // over the toes
    // Passing over the toes, the swing sole is `clear` above the ankle.
    EXPECT_NEAR(k.height - (-f.sole_center.z()), clear, 1e-12);
    // Tight: 1 mm further in, the clearance is lost.
    EXPECT_LT(sole_gap({k.back + 0.001, 0}), clear);
    EXPECT_LT(shank_gap({k.front - 0.001, 0}), clear);
    EXPECT_LT(sole_gap({0, k.half_width - 0.001}), clear);
  }
}

TEST(SwingDetour, ASoleOverTheSupportSoleIsPlantedOutPastItsNearerEdge) {
  FootModel f;
  f.length = 0.22;
  f.width = 0.09;
  const Eigen::Vector2d support(0, 0.09), fwd(1, 0);
  Eigen::Vector2d spot;
  // Beside it, clear: planted where it is.
  EXPECT_TRUE(ClearOfSupportSole({0.05, -0.01}, support, fwd, f, f, 0.02, &spot));
  EXPECT_EQ(spot, Eigen::Vector2d(0.05, -0.01));
  // Over its inner side: out sideways, the soles' long sides 2 cm apart.
  EXPECT_FALSE(ClearOfSupportSole({0.0, 0.03}, support, fwd, f, f, 0.02, &spot));
  EXPECT_NEAR(spot.y(), support.y() - f.width - 0.02, 1e-12);
  EXPECT_NEAR(spot.x(), 0.0, 1e-12);
  // Over its toes, most of the way past them: on ahead.
  EXPECT_FALSE(ClearOfSupportSole({0.2, 0.1}, support, fwd, f, f, 0.02, &spot));
  EXPECT_NEAR(spot.x(), f.length + 0.02, 1e-12);
  EXPECT_NEAR(spot.y(), 0.1, 1e-12);
  // The support foot turned: its own axes.
  EXPECT_FALSE(ClearOfSupportSole({0.03, 0.0}, {0, 0}, {0, 1}, f, f, 0.02, &spot));
  EXPECT_NEAR(std::abs(spot.x()), f.width + 0.02, 1e-12);
}

TEST(StepTarget, SprojIsAtLFromTheComTowardSdes) {
  const Eigen::Vector3d com(0, 0, 0.9), s_des(0.6, 0.1, 0.0);
  const double L = 0.7;
  const Eigen::Vector3d p = ProjectStepTarget(com, s_des, L);
  EXPECT_NEAR((p - com).norm(), L, 1e-12);
  EXPECT_NEAR((p - com).normalized().dot((s_des - com).normalized()), 1.0, 1e-12);
  // L shorter than the leg: the foot is held above the ground.
  EXPECT_GT(p.z(), 0.0);
}

TEST(StepLengths, ScaleWithTheRobotsOwnLengths) {
  const ControllerConfig config = LoadControllerConfig(test::ConfigPath());
  const RobotModel robot = LoadRobot(test::RobotPath());
  const RobotLengths own = LengthsOf(robot);
  EXPECT_NEAR(own.stance_width, 0.18, 1e-3);  // humanoid56's feet, 0.09 m either side
  EXPECT_NEAR(own.leg_length, robot.leg_length, 0.0);
  EXPECT_NEAR(own.sole_length, 0.22, 1e-9);
  const StepLengths m = ScaleStepLengths(config.stepping, own);
  // The metres these gains were searched in on humanoid56, to the rounding
  // of the shipped file (2 significant digits: within 3 %).
  EXPECT_NEAR(m.alpha, 0.05015, 0.03 * 0.05015);
  EXPECT_NEAR(m.min_step_width, 0.22, 0.03 * 0.22);
  EXPECT_NEAR(m.crossover_depth, 0.0945, 0.03 * 0.0945);
  EXPECT_NEAR(m.max_step_length, 0.7207, 0.03 * 0.7207);
  EXPECT_NEAR(m.l0, 0.24, 0.03 * 0.24);
  EXPECT_NEAR(m.ld, 0.77, 0.03 * 0.77);
  EXPECT_NEAR(m.lift_clearance, 0.03748, 0.03 * 0.03748);
  EXPECT_NEAR(m.swing_clearance, 0.018, 0.03 * 0.018);
  // A robot twice the size in every length steps twice as far.
  RobotLengths big = own;
  big.stance_width *= 2;
  big.leg_length *= 2;
  big.sole_length *= 2;
  const StepLengths b = ScaleStepLengths(config.stepping, big);
  EXPECT_NEAR(b.alpha, 2 * m.alpha, 1e-12);
  EXPECT_NEAR(b.min_step_width, 2 * m.min_step_width, 1e-12);
  EXPECT_NEAR(b.crossover_depth, 2 * m.crossover_depth, 1e-12);
  EXPECT_NEAR(b.max_step_length, 2 * m.max_step_length, 1e-12);
  EXPECT_NEAR(b.l0, 2 * m.l0, 1e-12);
  EXPECT_NEAR(b.ld, 2 * m.ld, 1e-12);
  EXPECT_NEAR(b.lift_clearance, 2 * m.lift_clearance, 1e-12);
  EXPECT_NEAR(b.swing_clearance, 2 * m.swing_clearance, 1e-12);
  // A wider stance alone moves only the lateral lengths.
  RobotLengths wide = own;
  wide.stance_width *= 2;
  const StepLengths w = ScaleStepLengths(config.stepping, wide);
  EXPECT_NEAR(w.min_step_width, 2 * m.min_step_width, 1e-12);
  EXPECT_EQ(w.max_step_length, m.max_step_length);
  EXPECT_EQ(w.ld, m.ld);
}

TEST(LandingAim, TheFootMeetsTheGroundAtTheTargetAndAsDeep) {
  const Eigen::Vector3d foot(0.0, 0.1, 0.04);
  const Eigen::Vector2d s_des(0.3, 0.2);
  const double ground = 0.0, depth = -0.02;
  // Straight at the target below s_des, the foot would meet the ground two
  // thirds of the way there: 0.1 m short.
  const Eigen::Vector3d below(s_des.x(), s_des.y(), depth);
  const double t_naive = foot.z() / (foot.z() - depth);
  const Eigen::Vector3d naive = foot + t_naive * (below - foot);
  EXPECT_GT((naive.head<2>() - s_des).norm(), 0.1);
  // Aimed by LandingAim, as deep, it meets the ground at s_des.
  const Eigen::Vector3d aim = LandingAim(foot, s_des, ground, depth);
  EXPECT_NEAR(aim.z(), depth, 1e-12);
  const double t = foot.z() / (foot.z() - aim.z());
  const Eigen::Vector3d meet = foot + t * (aim - foot);
  EXPECT_NEAR((meet.head<2>() - s_des).norm(), 0.0, 1e-12);
}

TEST(LandingAim, ATargetOnTheGroundOrAFootOnItIsAimedAtAsGiven) {
  const Eigen::Vector2d s_des(0.3, 0.2);
  const Eigen::Vector3d above = LandingAim({0.0, 0.1, 0.04}, s_des, 0.0, 0.01);
  EXPECT_TRUE(above.isApprox(Eigen::Vector3d(0.3, 0.2, 0.01)));
  const Eigen::Vector3d on = LandingAim({0.0, 0.1, 0.0}, s_des, 0.0, -0.02);
  EXPECT_TRUE(on.isApprox(Eigen::Vector3d(0.3, 0.2, -0.02)));
}

// Flies a point foot under TimedSwing's acceleration from `from`, at rest,
// for the swing's time, toward a target at `to` moving at `drift`; returns
// where it ends, and sets its last speed.
Eigen::Vector2d FlyTimedSwing(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                              const Eigen::Vector2d& drift, double T, double* speed) {
  const double dt = 1e-4;
  Eigen::Vector2d x = from, v = Eigen::Vector2d::Zero();
  for (double t = 0; t < T - 0.5 * dt; t += dt) {
    const SwingPoint p = TimedSwing(x, v, to + t * drift, 0.0, 0.05, T, t);
    v += dt * p.acceleration.head<2>();
    x += dt * v;
  }
  *speed = v.norm();
  return x;
}

TEST(TimedSwing, RisesToItsHeightAtMidSwingAndIsAtRestAtEitherEnd) {
  const Eigen::Vector2d foot(0.1, -0.09), target(0.5, -0.12), zero(0, 0);
  const double ground = 0.02, h = 0.07, T = 0.3;
  const SwingPoint start = TimedSwing(foot, zero, target, ground, h, T, 0.0);
  const SwingPoint mid = TimedSwing(foot, zero, target, ground, h, T, 0.5 * T);
  const SwingPoint end = TimedSwing(foot, zero, target, ground, h, T, T);
  EXPECT_NEAR(start.position.z(), ground, 1e-12);
  EXPECT_NEAR(mid.position.z(), ground + h, 1e-12);
  EXPECT_NEAR(end.position.z(), ground, 1e-12);
  EXPECT_NEAR(start.velocity.z(), 0.0, 1e-12);
  EXPECT_NEAR(mid.velocity.z(), 0.0, 1e-12);
  EXPECT_NEAR(end.velocity.z(), 0.0, 1e-12);
  // Across, the foot is where it is: only the acceleration steers it.
  EXPECT_EQ(mid.position.head<2>(), foot);
  // The height's velocity and acceleration are the rates of its position
  // and velocity.
  const double dt = 1e-6;
  for (double t = 0.01; t < T; t += 0.01) {
    const SwingPoint p = TimedSwing(foot, zero, target, ground, h, T, t);
    const SwingPoint a = TimedSwing(foot, zero, target, ground, h, T, t - dt);
    const SwingPoint b = TimedSwing(foot, zero, target, ground, h, T, t + dt);
    EXPECT_NEAR(p.velocity.z(), (b.position.z() - a.position.z()) / (2 * dt), 1e-6) << "t " << t;
    EXPECT_NEAR(p.acceleration.z(), (b.velocity.z() - a.velocity.z()) / (2 * dt), 1e-4)
        << "t " << t;
  }
}

TEST(TimedSwing, BringsTheFootToRestOnItsTargetWhenTheTimeIsUp) {
  const Eigen::Vector2d from(0.0, 0.1), to(0.45, 0.02), still(0, 0);
  const double T = 0.3;
  double speed = 0;
  // A still target: reached, at rest, on time.
  EXPECT_LT((FlyTimedSwing(from, to, still, T, &speed) - to).norm(), 0.005);
  EXPECT_LT(speed, 0.1);
  // A target running ahead at 1 m/s, as it does while the push goes on: met
  // where it is by then, but for the lag of a foot chasing it with the
  // shortest time to go, 2/3 × kMinTimeToGo × T × 1 m/s = 2 cm (a plan
  // fixed at lift-off would miss it by 0.3 m).
  const Eigen::Vector2d drift(1.0, 0.0);
  const double lag = 2.0 / 3.0 * kMinTimeToGo * T * drift.norm();
  EXPECT_LT((FlyTimedSwing(from, to, drift, T, &speed) - (to + T * drift)).norm(), 1.1 * lag);
}

TEST(PredictedCapturePoint, IsWhereTheInvertedPendulumsCapturePointGoes) {
  // ẍ = ω² (x - p): integrate the pendulum and compare its capture point.
  const double omega = std::sqrt(9.81 / 0.8), T = 0.35, dt = 1e-5;
  const Eigen::Vector2d cop(0.02, -0.09);
  Eigen::Vector2d x(0.05, 0.0), v(0.6, 0.15);
  const Eigen::Vector2d xi0 = x + v / omega;
  for (double t = 0; t < T - 0.5 * dt; t += dt) {
    const Eigen::Vector2d a = omega * omega * (x - cop);
    v += 0.5 * dt * a;
    x += dt * v;
    v += 0.5 * dt * omega * omega * (x - cop);
  }
  const Eigen::Vector2d xi = x + v / omega;
  EXPECT_LT((PredictedCapturePoint(xi0, cop, omega, T) - xi).norm(), 1e-6);
  // A capture point on the CoP stays there; no time, no change.
  EXPECT_LT((PredictedCapturePoint(cop, cop, omega, T) - cop).norm(), 1e-15);
  EXPECT_LT((PredictedCapturePoint(xi0, cop, omega, 0.0) - xi0).norm(), 1e-15);
}

}  // namespace
}  // namespace mstep

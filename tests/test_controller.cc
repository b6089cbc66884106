// The higher-level controller: the phase machine as a table, the collision
// avoidance triangle and s_proj's geometry.
#include <gtest/gtest.h>

#include "mstep/controller.h"

namespace mstep {
namespace {

struct Row {
  Phase from;
  PhaseSignals signals;
  Phase to;
  const char* why;
};

PhaseSignals Sig(std::initializer_list<bool PhaseSignals::*> set,
                 std::initializer_list<bool PhaseSignals::*> unset = {}) {
  PhaseSignals s;
  for (auto m : set) s.*m = true;
  for (auto m : unset) s.*m = false;
  return s;
}

TEST(PhaseMachine, TransitionTable) {
  using S = PhaseSignals;
  const Row rows[] = {
      {Phase::kBalance, Sig({}), Phase::kBalance, "quiet"},
      {Phase::kBalance, Sig({&S::trigger_outside}), Phase::kPreparatory, "trigger leaves polygon"},
      {Phase::kBalance, Sig({&S::trigger_outside}, {&S::stepping_enabled}), Phase::kBalance,
       "stepping switched off"},
      {Phase::kBalance, Sig({&S::trigger_outside}, {&S::settled}), Phase::kBalance,
       "just landed: settle first"},
      {Phase::kPreparatory, Sig({&S::trigger_outside}), Phase::kPreparatory, "waiting for lift"},
      {Phase::kPreparatory, Sig({&S::lift_outside}), Phase::kLifting, "lift indicator out"},
      {Phase::kPreparatory, Sig({&S::lift_outside}, {&S::swing_unloaded}), Phase::kPreparatory,
       "swing foot still loaded"},
      {Phase::kPreparatory, Sig({&S::recovered}), Phase::kBalance, "push absorbed"},
      {Phase::kPreparatory, Sig({&S::lift_outside, &S::recovered}), Phase::kLifting,
       "lift wins over recovery"},
      {Phase::kLifting, Sig({}), Phase::kLifting, "foot on its way"},
      {Phase::kLifting, Sig({&S::near_target}), Phase::kLanding, "within 2 cm of s_proj"},
      {Phase::kLifting, Sig({&S::touchdown}), Phase::kBalance, "early touchdown"},
      {Phase::kLanding, Sig({&S::near_target}), Phase::kLanding, "landing until contact"},
      {Phase::kLanding, Sig({&S::touchdown}), Phase::kBalance, "touchdown: decide again"},
      {Phase::kLanding, Sig({&S::touchdown}, {&S::stepping_enabled}), Phase::kBalance,
       "touchdown with stepping off"},
  };
  for (const Row& r : rows)
    EXPECT_EQ(NextPhase(r.from, r.signals), r.to)
        << PhaseName(r.from) << ": " << r.why << " -> " << PhaseName(NextPhase(r.from, r.signals));
}

TEST(PhaseMachine, EveryPhaseHasAName) {
  for (int p = 0; p < static_cast<int>(Phase::kCount); ++p)
    EXPECT_STRNE(PhaseName(static_cast<Phase>(p)), "?");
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

TEST(StepTarget, SprojIsAtLFromTheComTowardSdes) {
  const Eigen::Vector3d com(0, 0, 0.9), s_des(0.6, 0.1, 0.0);
  const double L = 0.7;
  const Eigen::Vector3d p = ProjectStepTarget(com, s_des, L);
  EXPECT_NEAR((p - com).norm(), L, 1e-12);
  EXPECT_NEAR((p - com).normalized().dot((s_des - com).normalized()), 1.0, 1e-12);
  // L shorter than the leg: the foot is held above the ground.
  EXPECT_GT(p.z(), 0.0);
}

}  // namespace
}  // namespace mstep

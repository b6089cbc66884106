// The viewer's logic without a window (keys to pushes and toggles), and the
// window itself starting under Xvfb.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include "cli_util.h"
#include "mstep/viewer.h"
#include "test_util.h"

namespace mstep {
namespace {

TEST(Viewer, NumberKeysPushFromEightHeadings) {
  EXPECT_EQ(KeyCommand(GLFW_KEY_1).action, ViewerAction::kPush);
  EXPECT_EQ(KeyCommand(GLFW_KEY_1).heading_deg, 0.0);    // forward
  EXPECT_EQ(KeyCommand(GLFW_KEY_3).heading_deg, 90.0);   // left
  EXPECT_EQ(KeyCommand(GLFW_KEY_5).heading_deg, 180.0);  // backward
  EXPECT_EQ(KeyCommand(GLFW_KEY_8).heading_deg, 315.0);
  EXPECT_EQ(KeyCommand(GLFW_KEY_9).action, ViewerAction::kNone);
  EXPECT_EQ(KeyCommand(GLFW_KEY_X).action, ViewerAction::kNone);
}

TEST(Viewer, KeyPushActsOnTheRobot) {
  Simulation sim(test::BaseScenario(2.0));
  ViewerSettings s;
  Apply(KeyCommand(GLFW_KEY_UP), &s, &sim);  // 110 N
  Apply(KeyCommand(GLFW_KEY_3), &s, &sim);   // to the left
  for (int i = 0; i < 100; ++i) sim.Step();
  EXPECT_NEAR(sim.push_force().y(), 110.0, 1e-9);
  EXPECT_NEAR(sim.push_force().x(), 0.0, 1e-9);
  EXPECT_GT(sim.state().com_vel.y(), 0.05);  // moving left
  for (int i = 0; i < 300; ++i) sim.Step();  // 0.3 s push is over
  EXPECT_EQ(sim.push_force().norm(), 0.0);
}

TEST(Viewer, TogglesAndSettings) {
  Simulation sim(test::BaseScenario(2.0));
  ViewerSettings s;
  const ControlOptions before = sim.controller().options();
  Apply(KeyCommand(GLFW_KEY_S), &s, &sim);
  Apply(KeyCommand(GLFW_KEY_C), &s, &sim);
  Apply(KeyCommand(GLFW_KEY_P), &s, &sim);
  const ControlOptions after = sim.controller().options();
  EXPECT_NE(after.stepping, before.stepping);
  EXPECT_NE(after.collision_avoidance, before.collision_avoidance);
  EXPECT_NE(after.balance_priority, before.balance_priority);
  Apply(KeyCommand(GLFW_KEY_SPACE), &s, &sim);
  EXPECT_TRUE(s.paused);
  Apply(KeyCommand(GLFW_KEY_N), &s, &sim);
  EXPECT_TRUE(s.single_step);
  Apply(KeyCommand(GLFW_KEY_LEFT_BRACKET), &s, &sim);
  EXPECT_EQ(s.slowdown, 2.0);
  Apply(KeyCommand(GLFW_KEY_PAGE_UP), &s, &sim);
  EXPECT_NEAR(s.push_duration, 0.35, 1e-12);
  Apply(KeyCommand(GLFW_KEY_DOWN), &s, &sim);
  EXPECT_EQ(s.push_force, 90.0);
  // Reset: back to the start, the toggles kept.
  for (int i = 0; i < 50; ++i) sim.Step();
  Apply(KeyCommand(GLFW_KEY_BACKSPACE), &s, &sim);
  EXPECT_EQ(sim.d()->time, 0.0);
  EXPECT_EQ(sim.controller().options().stepping, after.stepping);
  Apply(KeyCommand(GLFW_KEY_ESCAPE), &s, &sim);
  EXPECT_TRUE(s.quit);
}

TEST(Viewer, WindowOpensUnderXvfb) {
  const test::CliResult r =
      test::RunCli("view " MSTEP_SOURCE_DIR "/scenarios/demo.yaml --frames 30");
  EXPECT_EQ(r.code, 0) << r.out;
}

}  // namespace
}  // namespace mstep

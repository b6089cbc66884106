// The legs' sideways reach: against a biped whose reach is known in closed
// form, and on the G1 (whose legs barely cross) and humanoid56 (whose do).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "mstep/config.h"
#include "mstep/reach.h"
#include "test_util.h"

namespace mstep {
namespace {

// Straight legs of 0.8 m, hips 0.2 m apart, each with a hip roll (inward at
// most inward_limit, outward 1 rad) and an ankle roll whose axis passes
// through the sole's centre, standing on the floor in its keyframe.
std::string WriteRollBiped(double inward_limit) {
  const std::string dir = test::TempDir() + "/roll_biped";
  std::filesystem::create_directories(dir);
  std::string legs, motors;
  for (const char* s : {"left", "right"}) {
    const bool left = std::string(s) == "left";
    // +x turns a leg toward +y: outward for the left, inward for the right.
    const double lo = left ? -inward_limit : -1.0, hi = left ? 1.0 : inward_limit;
    legs += fmt::format(
        "<body name='leg_{0}' pos='0 {1} 0'>"
        "<joint name='hip_{0}' axis='1 0 0' range='{2} {3}'/>"
        "<geom type='capsule' fromto='0 0 0 0 0 -0.75' size='0.03' mass='3'/>"
        "<body name='foot_{0}' pos='0 0 -0.8'>"
        "<joint name='ankle_{0}' axis='1 0 0' range='-1 1'/>"
        "<geom type='box' pos='0.03 0 0.02' size='0.1 0.04 0.02' mass='0.5'/>"
        "</body></body>",
        s, left ? 0.1 : -0.1, lo, hi);
    motors += fmt::format(
        "<motor joint='hip_{0}' ctrlrange='-100 100'/><motor joint='ankle_{0}' "
        "ctrlrange='-100 100'/>",
        s);
  }
  std::ofstream(dir + "/biped.xml")
      << "<mujoco><compiler angle='radian'/><worldbody>"
         "<geom name='floor' type='plane' size='0 0 0.05'/>"
         "<body name='pelvis' pos='0 0 0.8'><freejoint/>"
         "<geom type='box' size='0.1 0.15 0.08' mass='8'/>"
         "<body name='torso' pos='0 0 0.1'><joint name='waist' axis='0 1 0' range='-1 1'/>"
         "<geom type='box' size='0.1 0.15 0.2' pos='0 0 0.2' mass='15'/></body>" +
             legs + "</body></worldbody><actuator><motor joint='waist' ctrlrange='-100 100'/>" +
             motors +
             "</actuator><keyframe><key name='stand' qpos='0 0 0.8 1 0 0 0 0 0 0 0 "
             "0'/></keyframe></mujoco>";
  std::ofstream(dir + "/biped.yaml")
      << "mjcf: biped.xml\npelvis: pelvis\ntrunk: torso\ndefault_pose_key: stand\nfeet:\n"
         "  left: {body: foot_left}\n  right: {body: foot_right}\n";
  return dir + "/biped.yaml";
}

TEST(LateralSoleReach, ARollOnlyLegReachesAsFarAsItsRangeAndTheSolesHeightAllow) {
  const RobotModel robot = LoadRobot(WriteRollBiped(0.1));
  const std::array<SoleReach, 2> reach = LateralSoleReach(robot);
  // Inward the hip's range binds: the sole 0.8 sin 0.1 across from its hip,
  // the other sole 0.2 m away. Outward the sole's height does: turned by θ it
  // rises 0.8 (1 - cos θ), at most 2 cm.
  const double across = 0.8 * std::sin(0.1) - 0.2;
  const double outward = 0.2 + 0.8 * std::sin(std::acos(1.0 - 0.02 / 0.8));
  for (const SoleReach& r : reach) {
    EXPECT_NEAR(r.across, across, 1e-3);
    EXPECT_LE(r.across, across + 1e-9);  // a bound from below: never beyond
    EXPECT_NEAR(r.outward, outward, 2e-3);
    EXPECT_LE(r.outward, outward + 1e-9);
  }
  // A wider range inward, and the sole's height binds that way too.
  const std::array<SoleReach, 2> wide = LateralSoleReach(LoadRobot(WriteRollBiped(0.5)));
  EXPECT_NEAR(wide[0].across, outward - 0.4, 2e-3);
}

TEST(LateralSoleReach, TheG1sLegsBarelyCrossAndHumanoid56sDo) {
  const SoleReachSearch quick{3000, 3, 1500, 0};
  const RobotModel g1 = LoadRobot(MSTEP_SOURCE_DIR "/models/unitree_g1.yaml");
  const RobotModel h56 = LoadRobot(test::RobotPath());
  const std::array<SoleReach, 2> g = LateralSoleReach(g1, quick);
  const std::array<SoleReach, 2> h = LateralSoleReach(h56, quick);
  const double stance = g1.default_stance.norm();
  for (int side = 0; side < 2; ++side) {
    // The G1's hip roll turns a leg inward by 0.52 rad at most: its sole gets
    // about as far as the other sole's centre, no farther. humanoid56's ball
    // hips take its sole several centimetres past.
    EXPECT_GT(g[side].across, -0.05);
    EXPECT_LT(g[side].across, 0.02);
    EXPECT_GT(g[side].outward, 1.6 * stance);
    EXPECT_GT(h[side].across, 0.03);
  }
  // The same search, the same reach.
  const std::array<SoleReach, 2> again = LateralSoleReach(g1, quick);
  EXPECT_EQ(again[0].across, g[0].across);
  EXPECT_EQ(again[1].outward, g[1].outward);
}

}  // namespace
}  // namespace mstep

// Shared helpers of the tests: the project's robot, MuJoCo warnings as failures.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "mstep/config.h"
#include "mstep/robot.h"
#include "mstep/simulation.h"

namespace mstep::test {

// A temporary folder of this test process's own, so that test runs side by
// side (two builds, ctest -j) never share files.
inline std::string TempDir() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "/mstep-test-" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string RobotPath() { return MSTEP_SOURCE_DIR "/models/humanoid56.yaml"; }
inline std::string ConfigPath() { return MSTEP_SOURCE_DIR "/config/paper.yaml"; }

// A scenario on the project's robot and the paper's gains.
inline Scenario BaseScenario(double sim_time) {
  Scenario s;
  s.robot = RobotPath();
  s.controller = ConfigPath();
  s.sim_time = sim_time;
  return s;
}

inline Scenario PushScenario(double force, double duration, double heading_deg, bool stepping,
                             double sim_time = 4.0) {
  Scenario s = BaseScenario(sim_time);
  s.pushes.push_back(Push{1.0, duration, force, heading_deg, "", Eigen::Vector3d::Zero()});
  s.options.stepping = stepping;
  return s;
}

// Fails the current test on any MuJoCo warning.
inline void ExpectNoMujocoWarnings(const mjData* d) {
  for (int i = 0; i < mjNWARNING; ++i) EXPECT_EQ(d->warning[i].number, 0) << "MuJoCo warning " << i;
}

}  // namespace mstep::test

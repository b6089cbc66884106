// Shared helpers of the tests: the project's robot, MuJoCo warnings as failures.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "mstep/config.h"
#include "mstep/robot.h"
#include "mstep/simulation.h"
#include "temp_dir.h"

namespace mstep::test {

// A temporary folder of this test process's own, removed when it ends.
inline std::string TempDir() { return OwnTempDir(::testing::TempDir(), "mstep-test-"); }

inline std::string RobotPath() { return MSTEP_SOURCE_DIR "/models/humanoid56.yaml"; }
inline std::string ConfigPath() { return MSTEP_SOURCE_DIR "/config/paper.yaml"; }

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The project's robot with its MJCF edited by `edit`, in a folder of its own
// (`name`, in TempDir()); returns its description.
inline std::string EditedRobot(const std::string& name,
                               const std::function<std::string(std::string)>& edit) {
  const std::string dir = TempDir() + "/" + name;
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/robot.xml") << edit(ReadText(MSTEP_SOURCE_DIR "/models/humanoid56.xml"));
  std::string desc = ReadText(RobotPath());
  desc = std::regex_replace(desc, std::regex("humanoid56\\.xml"), "robot.xml");
  std::ofstream(dir + "/robot.yaml") << desc;
  return dir + "/robot.yaml";
}

// The project's robot with every ankle motor limited to ±torque (N m) in
// place of its ±120 N m, in a folder of its own; returns its description.
inline std::string WeakAnkleRobot(const std::string& name, double torque) {
  return EditedRobot(name, [torque](std::string xml) {
    for (const char* motor : {"ankle_left_x", "ankle_left_y", "ankle_left_z", "ankle_right_x",
                              "ankle_right_y", "ankle_right_z"}) {
      const std::string strong = "ctrlrange=\"-120 120\"";
      xml.replace(xml.find(strong, xml.find(motor)), strong.size(),
                  "ctrlrange=\"" + std::to_string(-torque) + " " + std::to_string(torque) + "\"");
    }
    return xml;
  });
}

// The project's robot without the motors named (their joints passive), in a
// folder of its own; returns its description.
inline std::string WithoutMotors(const std::string& name, const std::vector<std::string>& motors) {
  return EditedRobot(name, [motors](std::string xml) {
    for (const std::string& motor : motors) {
      const std::size_t at = xml.find("<motor name=\"" + motor + "\"");
      EXPECT_NE(at, std::string::npos) << motor;
      if (at != std::string::npos) xml.erase(at, xml.find("/>", at) + 2 - at);
    }
    return xml;
  });
}

// humanoid56's MJCF `xml` with toes: each sole box split 3 cm behind its
// front, the front part on a body of its own (`toe_left`, `toe_right`), on
// a pitch hinge of that name with a motor and `armature` (its reflected
// inertia) if `jointed`, else welded to the foot; the keyframe to match.
inline std::string WithToes(std::string xml, bool jointed, double armature) {
  auto replace = [&](const std::string& from, const std::string& to, int count) {
    for (std::size_t at = 0; count-- > 0;) {
      at = xml.find(from, at);
      EXPECT_NE(at, std::string::npos) << from;
      if (at == std::string::npos) return;
      xml.replace(at, from.size(), to);
      at += to.size();
    }
  };
  for (const std::string side : {"left", "right"}) {
    const std::string joint = "<joint name=\"toe_" + side +
                              "\" type=\"hinge\" axis=\"0 1 0\" range=\"-0.5 0.5\" "
                              "damping=\"0.2\" armature=\"" +
                              std::to_string(armature) + "\"/>";
    replace("<geom name=\"sole_" + side +
                "\" class=\"sole\" pos=\"0.05 0 -0.0335\" size=\"0.11 0.045 0.025\"\n"
                "                  mass=\"0.784\"/>",
            "<geom name=\"sole_" + side +
                "\" class=\"sole\" pos=\"0.035 0 -0.0335\" size=\"0.095 0.045 0.025\" "
                "mass=\"0.68\"/><body name=\"toe_" +
                side + "\" pos=\"0.13 0 0\">" + (jointed ? joint : "") + "<geom name=\"toe_" +
                side +
                "\" class=\"sole\" pos=\"0.015 0 -0.0335\" size=\"0.015 0.045 0.025\" "
                "mass=\"0.104\"/></body>",
            1);
  }
  if (jointed) {
    replace("  </actuator>",
            "    <motor name=\"toe_left\" joint=\"toe_left\" ctrlrange=\"-30 30\"/>\n"
            "    <motor name=\"toe_right\" joint=\"toe_right\" ctrlrange=\"-30 30\"/>\n"
            "  </actuator>",
            1);
    replace("0.99567862 0 -0.092865998 0", "0.99567862 0 -0.092865998 0 0", 2);
  }
  return xml;
}

// humanoid56 with toes (WithToes, armature 0.01), its feet named with them.
inline std::string RobotWithToes(const std::string& name, bool jointed) {
  const std::string robot =
      EditedRobot(name, [&](const std::string& xml) { return WithToes(xml, jointed, 0.01); });
  std::string desc = ReadText(robot);
  for (const std::string side : {"left", "right"})
    desc = std::regex_replace(desc, std::regex("body: foot_" + side),
                              "bodies: [foot_" + side + ", toe_" + side + "]");
  std::ofstream(robot) << desc;
  return robot;
}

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

// Two runs that must be the same, bit for bit: their steps and where they end.
inline void ExpectSameRun(const RunSummary& a, const RunSummary& b) {
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(a.steps[i].lift_time, b.steps[i].lift_time) << "step " << i;
    EXPECT_EQ(a.steps[i].land_pos, b.steps[i].land_pos) << "step " << i;
  }
  EXPECT_EQ(a.final_com, b.final_com);
  EXPECT_EQ(a.fell, b.fell);
  EXPECT_EQ(a.recovered, b.recovered);
}

// The qpos address of a joint, by name (-1 if none).
inline int JointQpos(const RobotModel& robot, const char* joint) {
  const int j = mj_name2id(robot.m(), mjOBJ_JOINT, joint);
  return j < 0 ? -1 : robot.m()->jnt_qposadr[j];
}

// Fails the current test on any MuJoCo warning.
inline void ExpectNoMujocoWarnings(const mjData* d) {
  for (int i = 0; i < mjNWARNING; ++i) EXPECT_EQ(d->warning[i].number, 0) << "MuJoCo warning " << i;
}

// The robot description at `path` without its `controller:` gains, written to
// a temporary file named after `name`.
inline std::string WithoutOwnGains(const std::string& path, const std::string& name) {
  const std::string plain = ::testing::TempDir() + "/" + name + "_plain.yaml";
  std::ifstream in(path);
  std::ofstream out(plain);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("controller:", 0) == 0) break;
    out << line << "\n";
  }
  return plain;
}

}  // namespace mstep::test

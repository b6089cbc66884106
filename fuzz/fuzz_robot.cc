// Fuzzes the robot-description loader (models/*.yaml) on the project's MJCF:
// the description is the input; the MJCF it names lies beside it.
#include <mujoco/mujoco.h>

#include <filesystem>

#include "fuzz_util.h"
#include "mstep/robot.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = std::filesystem;
  mju_user_warning = [](const char*) {};  // MuJoCo's own warnings are not findings
  fs::copy_file(MSTEP_SOURCE_DIR "/models/humanoid56.xml", mstep::fuzz::Dir() + "/humanoid56.xml",
                fs::copy_options::overwrite_existing);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mstep::fuzz::WriteInput("robot.yaml", data, size);
  mstep::fuzz::ExpectLoadsOrError(path, [&] { mstep::LoadRobot(path); });
  return 0;
}

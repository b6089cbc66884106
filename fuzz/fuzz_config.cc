// Fuzzes the controller-gains loader (config/*.yaml).
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mstep::fuzz::WriteInput("gains.yaml", data, size);
  mstep::fuzz::ExpectLoadsOrError(path, [&] {
    const mstep::ControllerConfig c = mstep::LoadControllerConfig(path);
    mstep::ToYaml(c);
  });
  return 0;
}

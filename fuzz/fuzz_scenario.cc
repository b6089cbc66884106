// Fuzzes the scenario loader (scenarios/*.yaml).
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mstep::fuzz::WriteInput("scenario.yaml", data, size);
  mstep::fuzz::ExpectLoadsOrError(path, [&] {
    const mstep::Scenario s = mstep::LoadScenario(path);
    mstep::ToYaml(s);
  });
  return 0;
}

// `mstep bench`: the controller tick against mj_step of the same model.
#pragma once

#include <string>

namespace mstep {

struct BenchOptions {
  std::string robot;
  std::string controller;
  int samples = 3000;  // recorded states timed
  bool json = false;
};

// Records states from a forward push with stepping, then times the
// controller tick and mj_step on each; prints medians. Returns an exit code.
int RunBench(const BenchOptions& options);

}  // namespace mstep

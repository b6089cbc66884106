// `mstep bench`: the controller tick against mj_step of the same model.
#pragma once

#include <string>

namespace mstep {

struct BenchOptions {
  std::string robot;
  std::string controller;
  int samples = 3000;  // recorded states timed
  // The forward push the states are recorded under, as the velocity it gives
  // the whole robot (F T / m, m/s): the same for every robot, and one each
  // shipped robot stays up under (humanoid56: 84 N for 0.5 s, and it steps).
  double delta_v = 0.75;
  bool json = false;
};

// Records states from a forward push with stepping, then times the
// controller tick and mj_step on each; prints medians and what the states
// were (how many in a step, whether the robot fell). Returns an exit code.
int RunBench(const BenchOptions& options);

}  // namespace mstep

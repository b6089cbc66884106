// How far each leg of a robot reaches sideways, from its joints' ranges: can
// its legs cross (the paper's step for a sideways push), and how wide can it
// step out?
#pragma once

#include <array>
#include <cstdint>

#include "mstep/robot.h"

namespace mstep {

// One leg's reach, from the other sole's centre along the stance's lateral
// axis (m).
struct SoleReach {
  // The sole centre's farthest past the other sole's centre, toward and
  // beyond it: more than 0 and the legs can cross with the pelvis level.
  double across = 0.0;
  // Its farthest from the other sole's centre the other way: how wide apart
  // the soles can be (the room a side step has).
  double outward = 0.0;
};

struct SoleReachSearch {
  int samples = 20000;    // random poses of the leg's joints per search
  int climbs = 5;         // the best poses found, each hill-climbed
  int iterations = 2000;  // per climb
  std::uint64_t seed = 0;
};

// Each leg's reach (left, right) with the pelvis and the other leg held as
// they stand (RobotModel::default_qpos): the sole within 2 cm of its standing
// height and within 0.15 rad of flat, every joint of the leg within its range
// (hinges and balls). A search: a walk by damped least squares from the
// standing pose (the sole moved sideways 5 mm at a time, its height and tilt
// held), random poses, then hill-climbing from the best of them; so a bound
// from below on the true reach, the same for the same search. Throws Error if
// a leg has no hinge or ball joint, or the search's counts are negative.
std::array<SoleReach, 2> LateralSoleReach(const RobotModel& robot,
                                          const SoleReachSearch& search = {});

}  // namespace mstep

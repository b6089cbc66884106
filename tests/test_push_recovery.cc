// End to end: the robot in MuJoCo with the whole controller, pushed.
#include <gtest/gtest.h>

#include "test_util.h"

namespace mstep {
namespace {

RunSummary RunScenario(const Scenario& s) {
  Simulation sim(s);
  RunSummary r = sim.Run();
  test::ExpectNoMujocoWarnings(sim.d());
  return r;
}

TEST(QuietStanding, TenSecondsWithoutDrift) {
  const RunSummary r = RunScenario(test::BaseScenario(10.0));
  EXPECT_FALSE(r.fell);
  EXPECT_TRUE(r.recovered);
  EXPECT_EQ(r.solver_failures, 0);
  EXPECT_TRUE(r.steps.empty());
  EXPECT_LT((r.final_com - r.initial_com).norm(), 0.01);
}

struct InPlacePush {
  double force, duration, heading;
};

class PushInPlace : public ::testing::TestWithParam<InPlacePush> {};

TEST_P(PushInPlace, SurvivedWithSteppingOff) {
  const InPlacePush p = GetParam();
  const RunSummary r = RunScenario(test::PushScenario(p.force, p.duration, p.heading, false));
  EXPECT_FALSE(r.fell) << r.fall_reason << " at " << r.fall_time;
  EXPECT_TRUE(r.steps.empty());
  EXPECT_EQ(r.solver_failures, 0);
  // Back at rest near where it stood.
  EXPECT_TRUE(r.recovered);
  EXPECT_LT((r.final_com - r.initial_com).head<2>().norm(), 0.05);
}

INSTANTIATE_TEST_SUITE_P(Issue, PushInPlace,
                         ::testing::Values(InPlacePush{40, 0.2, 0}, InPlacePush{40, 0.2, 180},
                                           InPlacePush{30, 0.2, 90}, InPlacePush{30, 0.2, -90},
                                           InPlacePush{100, 0.2, 0}, InPlacePush{60, 0.2, 90}),
                         [](const ::testing::TestParamInfo<InPlacePush>& info) {
                           const InPlacePush& p = info.param;
                           return "F" + std::to_string(static_cast<int>(p.force)) + "N_heading" +
                                  std::to_string(static_cast<int>(p.heading + 360) % 360);
                         });

}  // namespace
}  // namespace mstep

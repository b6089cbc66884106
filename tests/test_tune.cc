// Choosing a robot's own gains: the selection rule, the push grids, and a
// real choice, the H1's deeper landing found from its description without it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "mstep/config.h"
#include "mstep/robot.h"
#include "mstep/tune.h"
#include "test_util.h"

namespace mstep {
namespace {

TEST(SelectForward, AddsTheBestCandidateWhileItAddsEnough) {
  // Additive scores: candidate 2 adds 8, then 0 adds 5; 3 adds 1, below the
  // minimum gain of 2, and 1 adds nothing: the choice is {2, 0}.
  const int adds[] = {5, 0, 8, 1};
  int calls = 0;
  auto score = [&](const std::vector<int>& set) {
    ++calls;
    int s = 10;
    for (int i : set) s += adds[i];
    return s;
  };
  std::vector<TuneTrial> trials;
  EXPECT_EQ(SelectForward(4, 2, score, &trials), (std::vector<int>{2, 0}));
  // The empty set, then 4, 3 and 2 candidates tried in the three rounds.
  EXPECT_EQ(calls, 1 + 4 + 3 + 2);
  ASSERT_EQ(trials.size(), 10u);
  EXPECT_TRUE(trials[0].set.empty());
  EXPECT_EQ(trials[0].recovered, 10);
  EXPECT_EQ(trials[3].set, (std::vector<int>{2}));
  EXPECT_EQ(trials[3].recovered, 18);
}

TEST(SelectForward, TiesGoToTheEarlierCandidateAndNothingIsAddedThatDoesNotHelp) {
  std::vector<TuneTrial> trials;
  EXPECT_EQ(SelectForward(
                3, 1, [](const std::vector<int>& set) { return set.empty() ? 0 : 4; }, &trials),
            (std::vector<int>{0}));
  trials.clear();
  EXPECT_TRUE(SelectForward(3, 1, [](const std::vector<int>&) { return 7; }, &trials).empty());
  EXPECT_EQ(trials.size(), 4u);
  trials.clear();
  EXPECT_TRUE(SelectForward(0, 1, [](const std::vector<int>&) { return 7; }, &trials).empty());
}

TEST(SelectForward, ASetThatCannotBeRunIsNeitherChosenNorRecorded) {
  // Candidate 1 scores best alone but cannot be combined with 0 (a score
  // below 0): after 1, candidate 0 is not tried; 2 adds enough.
  auto score = [](const std::vector<int>& set) {
    const bool has0 = std::count(set.begin(), set.end(), 0) > 0;
    const bool has1 = std::count(set.begin(), set.end(), 1) > 0;
    if (has0 && has1) return -1;
    return 10 + 3 * has0 + 6 * has1 + 2 * static_cast<int>(std::count(set.begin(), set.end(), 2));
  };
  std::vector<TuneTrial> trials;
  EXPECT_EQ(SelectForward(3, 2, score, &trials), (std::vector<int>{1, 2}));
  for (const TuneTrial& t : trials) EXPECT_GE(t.recovered, 0);
  // The empty set, three alone, then 1 + 2 only (1 + 0 cannot be run).
  EXPECT_EQ(trials.size(), 5u);
  // No set can be run with the one candidate: nothing is chosen.
  trials.clear();
  EXPECT_TRUE(SelectForward(
                  1, 1, [](const std::vector<int>& set) { return set.empty() ? 5 : -1; }, &trials)
                  .empty());
  EXPECT_EQ(trials.size(), 1u);
}

const GainCandidate& Candidate(const std::string& name) {
  const auto& all = RobotGainCandidates();
  const auto it =
      std::find_if(all.begin(), all.end(), [&](const GainCandidate& c) { return c.name == name; });
  EXPECT_NE(it, all.end()) << name;
  return *it;
}

TEST(CandidateForRobot, TheSolesFrictionIsTheRobotsAndTriedOnlyBelowThePlans) {
  const ControllerConfig shipped = LoadControllerConfig(DefaultControllerPath());
  ASSERT_EQ(shipped.contact.friction, 0.8);
  const GainCandidate& sole = Candidate("sole_friction");
  auto robot = [&](double friction) { return CandidateRobot{friction, true, shipped}; };
  std::string why;
  const GainCandidate g1 = CandidateForRobot(sole, robot(0.6), &why);
  EXPECT_EQ(why, "");
  EXPECT_EQ(g1.gains,
            (std::vector<std::pair<std::string, std::string>>{{"contact.friction", "0.6"}}));
  CandidateForRobot(sole, robot(1.0), &why);
  EXPECT_NE(why.find("(1) is not below the plan's (0.8)"), std::string::npos) << why;
  CandidateForRobot(sole, robot(0.8), &why);
  EXPECT_NE(why.find("not below"), std::string::npos) << why;
  CandidateForRobot(sole, robot(-1.0), &why);
  EXPECT_NE(why.find("not known"), std::string::npos) << why;
  CandidateForRobot(sole, robot(0.0), &why);
  EXPECT_NE(why.find("no friction"), std::string::npos) << why;
  // The value as the robot has it, not rounded to a few digits.
  EXPECT_EQ(CandidateForRobot(sole, robot(0.7999999), &why).gains[0].second, "0.7999999");
  // Every other candidate is the same on every robot.
  for (const GainCandidate& c : RobotGainCandidates()) {
    if (c.name == "sole_friction") continue;
    EXPECT_EQ(CandidateForRobot(c, robot(0.3), &why).gains, c.gains) << c.name;
    EXPECT_EQ(why, "") << c.name;
  }
}

TEST(CandidateForRobot, TheKneesBoundOnlyWhereItBoundsSomethingAndTheGainsAllowIt) {
  const ControllerConfig shipped = LoadControllerConfig(DefaultControllerPath());
  const GainCandidate& knee = Candidate("knee_limit_time");
  std::string why;
  CandidateForRobot(knee, {0.6, true, shipped}, &why);
  EXPECT_EQ(why, "");
  CandidateForRobot(knee, {0.6, false, shipped}, &why);
  EXPECT_EQ(why, "no knee was found in its legs");
  ControllerConfig bounded = shipped;
  bounded.tasks.joint_limit_time = 0.05;  // every joint's bound, the knees' among them
  CandidateForRobot(knee, {0.6, true, bounded}, &why);
  EXPECT_EQ(why, "tasks.joint_limit_time bounds the knees already");
  ControllerConfig objective = shipped;  // the H1's: the momentum rate an objective
  objective.tasks.momentum_constraint = false;
  CandidateForRobot(knee, {0.6, true, objective}, &why);
  EXPECT_EQ(why.rfind("the robot's own gains refuse it (", 0), 0u) << why;
  // The other candidates do not depend on the knees.
  CandidateForRobot(Candidate("landing_depth"), {0.6, false, bounded}, &why);
  EXPECT_EQ(why, "");
}

TEST(ForcesForSpeeds, WholeNewtonsOfTheSpeedsAskedWithoutRepeats) {
  const std::vector<double> speeds{0.2, 0.4, 0.6, 1.0, 2.0};
  const std::vector<double> f = ForcesForSpeeds(33.3, 0.5, speeds);
  ASSERT_EQ(f.size(), speeds.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_EQ(f[i], std::round(f[i]));
    EXPECT_NEAR(f[i] * 0.5 / 33.3, speeds[i], 0.5 * 0.5 / 33.3);  // within half a newton
  }
  // A light robot: 0.05 m/s and 0.06 m/s are both 1 N; kept once, ascending.
  const std::vector<double> light = ForcesForSpeeds(3.15, 0.5, {0.05, 0.06, 0.4, 0.8});
  EXPECT_EQ(light, (std::vector<double>{1, 3, 5}));
}

TEST(HeldOutSpeeds, BetweenAndBeyondTheTuningSpeeds) {
  const std::vector<double> h = HeldOutSpeeds({0.2, 0.4, 0.6, 0.8});
  const std::vector<double> expected{0.1, 0.3, 0.5, 0.7, 0.9};
  ASSERT_EQ(h.size(), expected.size());
  for (std::size_t i = 0; i < h.size(); ++i) EXPECT_NEAR(h[i], expected[i], 1e-12);
  EXPECT_EQ(HeldOutSpeeds({1.0}), (std::vector<double>{1.25}));
  // The defaults hold out what the tuning grid does not contain.
  const TuneSpec spec;
  ASSERT_TRUE(spec.held_out_speeds.empty());  // derived from the tuning speeds
  for (double dv : HeldOutSpeeds(spec.speeds))
    for (double tuned : spec.speeds) EXPECT_GT(std::abs(dv - tuned), 0.05);
}

TEST(HoldsOut, TheChoiceMustAddTheMinimumGainOfTheHeldOutPushesToo) {
  TuneResult r;
  r.min_gain = 0.02;  // of 100 pushes: 2
  r.held_out_before.resize(100);
  for (int i = 0; i < 10; ++i) r.held_out_before[i].recovered = true;
  r.held_out_after = r.held_out_before;
  EXPECT_TRUE(HoldsOut(r));  // nothing chosen
  r.chosen = {0};
  r.held_out_after[10].recovered = true;
  EXPECT_FALSE(HoldsOut(r));  // +1
  r.held_out_after[11].recovered = true;
  EXPECT_TRUE(HoldsOut(r));  // +2
  r.held_out_after[0].recovered = r.held_out_after[1].recovered = false;
  EXPECT_FALSE(HoldsOut(r));  // lost two of those recovered before
}

TEST(RobotGainCandidates, EachChangesTheShippedGainsAndNoneIsNamedTwice) {
  // A candidate is a switch the gains file leaves off: each of its keys is
  // known, its value valid, and applied it changes the shipped gains (a
  // candidate equal to the default would be tried for nothing).
  const ControllerConfig shipped = LoadControllerConfig(DefaultControllerPath());
  const std::string before = ToYaml(shipped);
  std::set<std::string> names;
  for (const GainCandidate& candidate : RobotGainCandidates()) {
    std::string why;  // on soles more slippery than the plan assumes
    const GainCandidate c = CandidateForRobot(candidate, {0.5, true, shipped}, &why);
    EXPECT_EQ(why, "") << c.name;
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_FALSE(c.symptom.empty()) << c.name;
    ControllerConfig with;
    ASSERT_NO_THROW(with = WithOverrides(shipped, c.gains, "candidate " + c.name)) << c.name;
    EXPECT_NE(ToYaml(with), before) << c.name;
  }
  for (const char* name : {"crossover_hold", "crossover_reach", "lift_unloading", "knee_limit_time",
                           "ankle_cop_limit", "sole_friction"})
    EXPECT_EQ(names.count(name), 1u) << name;
}

TEST(Tune, BadInputNamesTheOption) {
  auto expect_error = [](TuneSpec spec, const std::string& needle) {
    try {
      Tune(spec);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  TuneSpec spec;
  spec.candidates = {"landing_depth", "softer_knees"};
  expect_error(spec, "tune: --candidates: unknown candidate 'softer_knees'");
  spec = TuneSpec();
  spec.speeds = {};
  expect_error(spec, "tune: --speeds");
  spec = TuneSpec();
  spec.start_times = {-1};
  expect_error(spec, "tune: --times");
  spec = TuneSpec();
  spec.min_gain = NAN;
  expect_error(spec, "tune: --min-gain");
}

TEST(Tune, FindsTheH1sDeeperLandingFromItsDescriptionWithoutIt) {
  // Forward pushes of 0.8, 1.2 and 1.6 m/s on the H1 without its own gains:
  // its landings hover over a straight support leg and it falls from all
  // three. Of two candidates, the deeper landing recovers them and is chosen
  // (the H1's description has it); the momentum objective alone does not
  // help forward, and with the landing depth adds nothing more.
  ASSERT_FALSE(MenagerieDir().empty()) << "MuJoCo Menagerie's models are not installed";
  TuneSpec spec;
  spec.robot = test::WithoutOwnGains(MSTEP_SOURCE_DIR "/models/unitree_h1.yaml", "tune_h1");
  spec.candidates = {"momentum_objective", "landing_depth"};
  spec.headings_deg = {0};
  spec.speeds = {0.8, 1.2, 1.6};
  spec.start_times = {1.0};
  spec.held_out_headings_deg = {10};
  spec.held_out_speeds = {1.0, 1.4};
  spec.held_out_start_times = {1.08};
  spec.workers = 2;
  std::vector<std::string> lines;
  const TuneResult r = Tune(spec, [&](const std::string& line) { lines.push_back(line); });
  ASSERT_EQ(r.candidates.size(), 2u);
  ASSERT_EQ(r.chosen, (std::vector<int>{1}));
  EXPECT_EQ(r.candidates[1].name, "landing_depth");
  EXPECT_EQ(
      r.gains,
      (std::vector<std::pair<std::string, std::string>>{{"stepping.landing_depth", "0.094"}}));
  ASSERT_EQ(r.tuning_before.size(), 3u);
  EXPECT_EQ(RecoveredCount(r.tuning_before), 0);
  EXPECT_EQ(RecoveredCount(r.tuning_after), 3);
  // Both sets' runs are the forces of their speeds on this robot's mass.
  EXPECT_EQ(r.tuning.forces, ForcesForSpeeds(r.mass, 0.5, spec.speeds));
  EXPECT_EQ(r.held_out_before.size(), 2u);
  EXPECT_EQ(r.held_out_after.size(), 2u);
  EXPECT_GE(RecoveredCount(r.held_out_after), RecoveredCount(r.held_out_before));
  EXPECT_EQ(HoldsOut(r), RecoveredCount(r.held_out_after) > RecoveredCount(r.held_out_before));
  // The trials: the robot alone, each candidate, then the other one added.
  ASSERT_EQ(r.trials.size(), 4u);
  EXPECT_EQ(r.trials[3].set, (std::vector<int>{1, 0}));
  EXPECT_EQ(lines.size(), 4u + 2u);

  // The choice, as a description's controller: block, loads with the plain
  // description and sets the landing depth.
  const std::string dir = ::testing::TempDir() + "/tune_h1";
  std::filesystem::create_directories(dir);
  WriteTuneFiles(r, dir);
  for (const char* f : {"tune.md", "gains.yaml", "trials.csv", "tuning_before/runs.csv",
                        "held_out_after/envelope.csv"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/" + f)) << f;
  std::stringstream description;
  description << std::ifstream(spec.robot).rdbuf() << std::ifstream(dir + "/gains.yaml").rdbuf();
  const std::string tuned = ::testing::TempDir() + "/tune_h1_tuned.yaml";
  std::ofstream(tuned) << description.str();
  const RobotModel robot = LoadRobot(tuned);
  EXPECT_EQ(robot.controller_overrides, r.gains);

  // On the shipped H1, which has it, the landing depth is not tried again.
  spec.robot = MSTEP_SOURCE_DIR "/models/unitree_h1.yaml";
  spec.candidates = {"landing_depth"};
  const TuneResult shipped = Tune(spec);
  EXPECT_TRUE(shipped.candidates.empty());
  EXPECT_EQ(shipped.skipped, (std::vector<std::string>{"landing_depth"}));
  EXPECT_TRUE(shipped.chosen.empty());
  EXPECT_EQ(RecoveredCount(shipped.tuning_before), 3);
}

TEST(Tune, TriesOnARobotOnlyTheCandidatesThatApplyToIt) {
  // The G1's soles have friction 0.6 on the floor, below the plan's 0.8:
  // sole_friction plans with theirs. The H1's own gains drop the momentum
  // constraint, which the knees' bound needs: knee_limit_time is not tried
  // there, and says why. humanoid56's soles (1.0) grip as the plan assumes.
  ASSERT_FALSE(MenagerieDir().empty()) << "MuJoCo Menagerie's models are not installed";
  TuneSpec spec;
  spec.candidates = {"sole_friction", "knee_limit_time"};
  spec.headings_deg = {0};
  spec.speeds = {0.4};
  spec.start_times = {1.0};
  spec.held_out_headings_deg = {10};
  spec.held_out_speeds = {0.5};
  spec.held_out_start_times = {1.08};
  spec.sim_time = 3.0;
  spec.robot = MSTEP_SOURCE_DIR "/models/unitree_g1.yaml";
  const TuneResult g1 = Tune(spec);
  ASSERT_EQ(g1.candidates.size(), 2u);
  EXPECT_EQ(g1.candidates[0].gains,
            (std::vector<std::pair<std::string, std::string>>{{"contact.friction", "0.6"}}));
  EXPECT_TRUE(g1.not_for_robot.empty());
  EXPECT_EQ(g1.trials.size(), 1u + 2u + (g1.chosen.empty() ? 0u : 1u));

  spec.robot = MSTEP_SOURCE_DIR "/models/unitree_h1.yaml";
  spec.candidates = {"knee_limit_time"};
  const TuneResult h1 = Tune(spec);
  EXPECT_TRUE(h1.candidates.empty());
  ASSERT_EQ(h1.not_for_robot.size(), 1u);
  EXPECT_NE(h1.not_for_robot[0].find("knee_limit_time: the robot's own gains refuse it"),
            std::string::npos)
      << h1.not_for_robot[0];
  EXPECT_NE(TuneReport(h1).find("Not tried on this robot: knee_limit_time"), std::string::npos);

  spec.robot = "";  // humanoid56
  spec.candidates = {"sole_friction", "knee_limit_time"};
  // Gains whose joint bound is on bound the knees already.
  std::string gains = test::ReadText(DefaultControllerPath());
  const std::string off = "joint_limit_time: 0 ";
  ASSERT_NE(gains.find(off), std::string::npos);
  gains.replace(gains.find(off), off.size(), "joint_limit_time: 0.02 ");
  spec.controller = ::testing::TempDir() + "/tune_joint_limits.yaml";
  std::ofstream(spec.controller) << gains;
  const TuneResult h56 = Tune(spec);
  EXPECT_TRUE(h56.candidates.empty());
  ASSERT_EQ(h56.not_for_robot.size(), 2u);
  EXPECT_NE(h56.not_for_robot[0].find("is not below the plan's"), std::string::npos);
  EXPECT_NE(h56.not_for_robot[1].find("knee_limit_time: tasks.joint_limit_time bounds the knees"),
            std::string::npos)
      << h56.not_for_robot[1];
}

}  // namespace
}  // namespace mstep

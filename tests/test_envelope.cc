// Envelope sweeps: the limit per heading, number lists, workers and parts that
// do not change the results.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mstep/config.h"
#include "mstep/envelope.h"
#include "test_util.h"

namespace mstep {
namespace {

EnvelopeRun MadeUp(double heading, double force, double start, bool stepping, bool recovered) {
  EnvelopeRun r;
  r.heading_deg = heading;
  r.force = force;
  r.start_time = start;
  r.stepping = stepping;
  r.recovered = recovered;
  return r;
}

TEST(Envelope, TheLimitIsTheLargestForceRecoveredWithEveryWeakerOneAtEveryStart) {
  EnvelopeSpec spec;
  spec.headings_deg = {0, 90};
  spec.forces = {50, 100, 150, 200};
  spec.start_times = {1.0, 1.2};
  spec.stepping = {true, false};
  std::vector<EnvelopeRun> runs;
  for (double f : spec.forces)
    for (double t : spec.start_times) {
      // Heading 0: stepping recovers up to 150 N except 100 N late (a gap);
      // heading 90: up to 200 N. Postural: 50 N only, at both.
      const bool gap = f == 100 && t == 1.2;
      runs.push_back(MadeUp(0, f, t, true, f <= 150 && !gap));
      runs.push_back(MadeUp(0, f, t, false, f <= 50));
      runs.push_back(MadeUp(90, f, t, true, true));
      runs.push_back(MadeUp(90, f, t, false, f <= 50 || f == 200));  // 200 N alone does not count
    }
  const std::vector<EnvelopeLimit> limits = EnvelopeLimits(spec, runs);
  ASSERT_EQ(limits.size(), 2u);
  EXPECT_EQ(limits[0].stepping, 50);  // the late 100 N push ends the streak
  EXPECT_EQ(limits[0].postural, 50);
  EXPECT_EQ(limits[1].stepping, 200);
  EXPECT_EQ(limits[1].postural, 50);
  const std::string line = EnvelopeSummaryLine(runs, limits);
  EXPECT_NE(line.find("stepping_min_N=50 stepping_min_heading_deg=0"), std::string::npos) << line;
  EXPECT_NE(line.find("postural_max_N=50"), std::string::npos) << line;
  // Two headings: the median is the mean of their limits, not the larger one.
  EXPECT_NE(line.find("stepping_median_N=125 "), std::string::npos) << line;
}

TEST(Envelope, TheLimitsTableGivesDeltaVTheRatioAndBoundsAtTheLargestForce) {
  EnvelopeSpec spec;
  spec.headings_deg = {0, 90, 180};
  spec.forces = {10, 20, 30};
  spec.durations = {0.5};
  spec.stepping = {true, false};
  std::vector<EnvelopeRun> runs;
  // Forward: stepping recovers every force swept, postural balance 10 N; to
  // the left 20 N against 10 N; backward stepping 10 N, postural none.
  for (double h : spec.headings_deg)
    for (double f : spec.forces) {
      const double step_limit = h == 0 ? 30 : h == 90 ? 20 : 10;
      const double postural_limit = h == 180 ? 0 : 10;
      runs.push_back(MadeUp(h, f, 1.0, true, f <= step_limit));
      runs.push_back(MadeUp(h, f, 1.0, false, f <= postural_limit));
    }
  for (EnvelopeRun& r : runs) r.mass = 25;  // Δv = F · 0.5 / 25 = F / 50
  const std::vector<EnvelopeLimit> limits = EnvelopeLimits(spec, runs);
  const std::string table = LimitsTable(spec, runs, limits);
  // 30 N is the largest force swept: a bound from below, and so its ratio.
  EXPECT_NE(table.find("| 0° | ≥ 30 N (0.60 m/s) | 10 N (0.20 m/s) | ≥ 3.00 |"), std::string::npos)
      << table;
  EXPECT_NE(table.find("| 90° | 20 N (0.40 m/s) | 10 N (0.20 m/s) | 2.00 |"), std::string::npos)
      << table;
  EXPECT_NE(table.find("| 180° | 10 N (0.20 m/s) | none | – | 1 of 3 | 0 of 3 |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| 90° | 20 N (0.40 m/s) | 10 N (0.20 m/s) | 2.00 | 2 of 3 | 1 of 3 |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("Forward: ≥ 30 N (0.60 m/s). Weakest heading: 180°, 10 N (0.20 m/s). "
                       "Stepping recovers twice postural balance's limit or more at 2 of 3 "
                       "headings. Recovered: stepping 6 of 9, postural balance alone 2 of 9.\n"),
            std::string::npos)
      << table;

  // One mode only: its column, no ratio; several durations: no Δv.
  std::vector<EnvelopeRun> stepping_only;
  for (const EnvelopeRun& r : runs)
    if (r.stepping) stepping_only.push_back(r);
  spec.durations = {0.3, 0.5};
  spec.stepping = {true};
  const std::string one = LimitsTable(spec, stepping_only, EnvelopeLimits(spec, stepping_only));
  EXPECT_NE(one.find("| heading | stepping | recovered, stepping |\n|---|---|---|\n"
                     "| 0° | ≥ 30 N | 3 of 3 |"),
            std::string::npos)
      << one;
  EXPECT_NE(one.find("Recovered: stepping 6 of 9.\n"), std::string::npos) << one;
  EXPECT_EQ(one.find("Unstable"), std::string::npos) << one;
  // Runs MuJoCo reset are counted as falls, and counted.
  stepping_only[7].fell = true, stepping_only[7].recovered = false,
  stepping_only[7].unstable = true;
  stepping_only[8].fell = true, stepping_only[8].recovered = false,
  stepping_only[8].unstable = true;
  const std::string reset = LimitsTable(spec, stepping_only, EnvelopeLimits(spec, stepping_only));
  EXPECT_NE(reset.find("Unstable (MuJoCo reset the simulation after a bad number; counted as "
                       "falls): 2 of 9 pushes (runs.csv: unstable).\n"),
            std::string::npos)
      << reset;
  EXPECT_EQ(one.find("postural"), std::string::npos) << one;
  EXPECT_EQ(one.find("m/s"), std::string::npos) << one;
}

// A heading that recovers nothing is the weakest wherever it comes in the
// sweep, first or among stronger ones.
TEST(Envelope, AHeadingRecoveringNothingIsTheWeakestWhereverItComes) {
  EnvelopeSpec spec;
  spec.forces = {10, 20, 30};
  spec.durations = {0.5};
  spec.stepping = {true};
  for (double none_at : {0.0, 90.0, 180.0}) {
    spec.headings_deg = {0, 90, 180};
    std::vector<EnvelopeRun> runs;
    for (double h : spec.headings_deg)
      for (double f : spec.forces)
        runs.push_back(MadeUp(h, f, 1.0, true, h != none_at && f <= (h == 0 ? 30 : 20)));
    for (EnvelopeRun& r : runs) r.mass = 25;
    const std::string table = LimitsTable(spec, runs, EnvelopeLimits(spec, runs));
    EXPECT_NE(table.find(fmt::format("Weakest heading: {:g}°, none.", none_at)),
              std::string::npos)
        << table;
  }
}

TEST(Envelope, NoneRecoveredIsMinusOne) {
  EnvelopeSpec spec;
  spec.forces = {50};
  const std::vector<EnvelopeRun> runs{MadeUp(0, 50, 1.0, true, false)};
  EXPECT_EQ(EnvelopeLimits(spec, runs)[0].stepping, -1);
}

TEST(Envelope, NumberListsAndRanges) {
  EXPECT_EQ(ParseNumberList("0:90:45", "x"), (std::vector<double>{0, 45, 90}));
  EXPECT_EQ(ParseNumberList("1.0,1.17, 1.3", "x").size(), 3u);
  EXPECT_EQ(ParseNumberList("60:150:10", "x").back(), 150);
  for (const char* bad : {"", "a", "1,,2", "10:0:5", "0:10:0", "0:10:-1", "1:2:3:4", "nan"}) {
    try {
      ParseNumberList(bad, "sweep: --forces");
      ADD_FAILURE() << "'" << bad << "' accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--forces"), std::string::npos) << e.what();
    }
  }
}

TEST(Envelope, BadSpecsAreRefused) {
  EnvelopeSpec spec;
  spec.forces = {100, 50};
  EXPECT_THROW(RunEnvelope(spec), Error);  // not ascending
  spec.forces = {50};
  spec.durations = {-0.5};
  EXPECT_THROW(RunEnvelope(spec), Error);
  spec.durations = {0.5};
  spec.workers = 0;
  EXPECT_THROW(RunEnvelope(spec), Error);
  spec.workers = 1;
  spec.robot = "/no/such/robot.yaml";
  EXPECT_THROW(RunEnvelope(spec), Error);
}

// Two headings, no push and 90 N, stepping and postural balance: 8 short runs.
EnvelopeSpec EightPushes() {
  EnvelopeSpec spec;
  spec.headings_deg = {0, 90};
  spec.forces = {0, 90};
  spec.start_times = {0.3};
  spec.durations = {0.4};
  spec.stepping = {true, false};
  spec.sim_time = 2.0;
  return spec;
}

// The same pushes give the same results, bit for bit, with one worker or two.
TEST(Envelope, WorkersDoNotChangeTheResults) {
  EnvelopeSpec spec = EightPushes();
  spec.workers = 1;
  const std::vector<EnvelopeRun> one = RunEnvelope(spec);
  spec.workers = 2;
  const std::vector<EnvelopeRun> two = RunEnvelope(spec);
  ASSERT_EQ(one.size(), 8u);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].heading_deg, two[i].heading_deg);
    EXPECT_EQ(one[i].force, two[i].force);
    EXPECT_EQ(one[i].stepping, two[i].stepping);
    EXPECT_EQ(one[i].recovered, two[i].recovered);
    EXPECT_EQ(one[i].steps, two[i].steps);
    EXPECT_EQ(one[i].max_com_speed, two[i].max_com_speed);
    EXPECT_EQ(one[i].min_com_height, two[i].min_com_height);
    EXPECT_EQ(one[i].max_trunk_pitch, two[i].max_trunk_pitch);
  }
  // The runs are what they say: no push stands still, a 90 N push moves the CoM.
  EXPECT_LT(one[0].max_com_speed, 0.05);
  EXPECT_GT(one[2].max_com_speed, 0.3);
  EXPECT_GE(one[2].steps, 1);  // 90 N forward with stepping steps
  EXPECT_EQ(one[3].steps, 0);  // postural balance alone never does
}

// A sweep run in parts (as on a cluster's machines), put together in order,
// is the sweep: the same pushes, the same results, bit for bit.
TEST(Envelope, PartsPutTogetherAreTheSweep) {
  EnvelopeSpec spec = EightPushes();
  ASSERT_EQ(EnvelopePushCount(spec), 8);
  const std::vector<EnvelopeRun> whole = RunEnvelope(spec);
  std::vector<EnvelopeRun> parts;
  for (const auto& [first, count] : {std::pair{0, 3}, {3, 0}, {3, 4}, {7, 1}}) {
    const std::vector<EnvelopeRun> part = RunEnvelopePart(spec, first, count);
    ASSERT_EQ(part.size(), static_cast<std::size_t>(count));
    parts.insert(parts.end(), part.begin(), part.end());
  }
  ASSERT_EQ(parts.size(), whole.size());
  for (std::size_t i = 0; i < whole.size(); ++i) {
    EXPECT_EQ(parts[i].heading_deg, whole[i].heading_deg) << i;
    EXPECT_EQ(parts[i].force, whole[i].force) << i;
    EXPECT_EQ(parts[i].stepping, whole[i].stepping) << i;
    EXPECT_EQ(parts[i].recovered, whole[i].recovered) << i;
    EXPECT_EQ(parts[i].steps, whole[i].steps) << i;
    EXPECT_EQ(parts[i].max_com_speed, whole[i].max_com_speed) << i;
    EXPECT_EQ(parts[i].min_com_height, whole[i].min_com_height) << i;
  }
  // Pushes that differ: the order is the sweep's, not any order.
  EXPECT_NE(whole[0].max_com_speed, whole[2].max_com_speed);
  // A part beyond the sweep, or a bad spec, is refused; count 0 only checks.
  EXPECT_THROW(RunEnvelopePart(spec, 7, 2), Error);
  EXPECT_THROW(RunEnvelopePart(spec, -1, 1), Error);
  EXPECT_TRUE(RunEnvelopePart(spec, 8, 0).empty());
  spec.robot = "/no/such/robot.yaml";
  EXPECT_THROW(RunEnvelopePart(spec, 0, 0), Error);
}

}  // namespace
}  // namespace mstep

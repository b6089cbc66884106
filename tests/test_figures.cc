// Figures and video from runs, through the command line: plots hold the data
// they claim, headless rendering gives the frames asked for and they show the
// robot.
#include <gtest/gtest.h>

#include "paper_command.h"

#include "test_util.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.h"

namespace {

namespace fs = std::filesystem;

int Mstep(const std::string& args, std::string* out) {
  const mstep::test::CliResult r = mstep::test::RunCli(args);
  *out = r.out;
  return r.code;
}

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

std::string Temp(const std::string& name) {
  const std::string d = mstep::test::TempDir() + "/" + name;
  fs::remove_all(d);
  return d;
}

TEST(Figures, Fig12FootprintsAreWhereTheStepsLanded) {
  const std::string dir = Temp("fig_push");
  std::string out;
  ASSERT_EQ(Mstep("push --force 85 --duration 0.5 --heading 0 --sim-time 3 --out " + dir, &out), 0)
      << out;
  ASSERT_EQ(Mstep("plot " + dir, &out), 0) << out;
  for (const char* f : {"fig12.png", "fig12.svg", "cop.png", "cop.svg", "lift_cop.png"})
    EXPECT_GT(fs::file_size(dir + "/" + f), 1000u) << f;
  // steps.csv, which fig12 draws the footprints from: the two feet at the
  // start, then each step's landing as in summary.json.
  const auto steps = ReadCsv(dir + "/steps.csv");
  ASSERT_GE(steps.size(), 4u);  // header, two feet, at least one step
  std::ifstream js(dir + "/summary.json");
  std::stringstream summary;
  summary << js.rdbuf();
  const std::string land = "\"land_pos\": [" + steps[3][6] + ", " + steps[3][7] + "]";
  EXPECT_NE(summary.str().find(land), std::string::npos) << land << "\n" << summary.str();
  // The CoPs at lift (the Fig. 5 analogue) lie on the soles they belong to.
  for (int c = 11; c <= 14; ++c) {
    const double v = std::stod(steps[3][c]);
    const double half = std::stod(steps[3][c % 2 == 1 ? 9 : 10]) / 2;
    EXPECT_LE(std::abs(v), half + 1e-9) << steps[0][c];
  }
  // The swing foot path of panel (b) is in the log during the swing.
  const auto log = ReadCsv(dir + "/log.csv");
  int col = -1;
  for (std::size_t i = 0; i < log[0].size(); ++i)
    if (log[0][i] == "swing_z") col = static_cast<int>(i);
  ASSERT_GE(col, 0);
  double top = 0;
  for (std::size_t r = 1; r < log.size(); ++r)
    if (!log[r][col].empty()) top = std::max(top, std::stod(log[r][col]));
  EXPECT_GT(top, 0.03);  // the foot cleared the ground
  // The SVG carries the footprint rectangles' legend and the CoM path.
  std::ifstream svg(dir + "/fig12.svg");
  std::stringstream s;
  s << svg.rdbuf();
  EXPECT_NE(s.str().find("footprints"), std::string::npos);
  EXPECT_NE(s.str().find("CoM"), std::string::npos);
}

TEST(Figures, SweepGivesStepLengthAgainstForce) {
  const std::string dir = Temp("fig_sweep");
  std::string out;
  ASSERT_EQ(Mstep("sweep --forces 70:90:20 --sim-time 3 --out " + dir, &out), 0) << out;
  const auto rows = ReadCsv(dir + "/sweep.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][0], "70");
  EXPECT_EQ(rows[2][0], "90");
  EXPECT_LT(std::stod(rows[1][6]), std::stod(rows[2][6]));  // longer step at 90 N
  EXPECT_GT(fs::file_size(dir + "/sweep.png"), 1000u);
  EXPECT_EQ(Mstep("sweep --forces 90:70:10 --out " + dir, &out), 2);
  EXPECT_NE(out.find("--forces"), std::string::npos);
}

// Mean colour of a rectangle of an RGB frame.
std::array<double, 3> Mean(const std::vector<unsigned char>& rgb, int w, int x0, int y0, int x1,
                           int y1) {
  std::array<double, 3> m{0, 0, 0};
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x, ++n)
      for (int c = 0; c < 3; ++c) m[c] += rgb[3 * (y * w + x) + c];
  for (double& v : m) v /= std::max(n, 1);
  return m;
}

TEST(Figures, HeadlessRenderGivesFramesThatShowTheRobot) {
  const std::string dir = Temp("fig_render");
  const std::string scenario = dir + ".yaml";
  std::ofstream(scenario) << "sim_time: 1.5\nrobot: " MSTEP_SOURCE_DIR
                             "/models/humanoid56.yaml\n"
                             "pushes:\n  - {time: 0.5, duration: 0.2, force: 40, heading_deg: 0}\n";
  std::string out;
  ASSERT_EQ(
      Mstep("render " + scenario + " --fps 10 --width 320 --height 240 --keyframes 3 --out " + dir,
            &out),
      0)
      << out;
  EXPECT_NE(out.find("15 frames"), std::string::npos) << out;  // 1.5 s at 10 fps
  EXPECT_GT(fs::file_size(dir + "/video.mp4"), 1000u);
  ASSERT_TRUE(fs::exists(dir + "/keyframe_1.png"));
  ASSERT_TRUE(fs::exists(dir + "/strip.png"));
  for (const char* f : {"summary.json", "log.csv", "steps.csv", "scenario.yaml", "controller.yaml"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;  // what ran, as every run folder has it
  // Decode a key frame: the robot in the middle differs from the floor below.
  const std::string raw = dir + "/key.rgb";
  ASSERT_EQ(std::system(("ffmpeg -loglevel error -y -i " + dir + "/keyframe_1.png -f rawvideo " +
                         "-pix_fmt rgb24 " + raw)
                            .c_str()),
            0);
  std::ifstream in(raw, std::ios::binary);
  std::vector<unsigned char> rgb((std::istreambuf_iterator<char>(in)), {});
  ASSERT_EQ(rgb.size(), 320u * 240u * 3u);
  const auto robot = Mean(rgb, 320, 150, 60, 170, 100);  // trunk, centre of the view
  const auto floor = Mean(rgb, 320, 10, 200, 60, 235);   // floor, bottom left
  double diff = 0;
  for (int c = 0; c < 3; ++c) diff += std::abs(robot[c] - floor[c]);
  EXPECT_GT(diff, 30.0) << "robot and floor look alike: the frame may be blank";
}

}  // namespace

namespace {

// The report's row says what the run's summary says (made-up summaries; the
// experiments' own behaviour is the stepping tests' to check).
TEST(Figures, PaperReportRowsStateEachOutcome) {
  using namespace mstep;
  const PaperExperiment e{"diagonal_120", "Diagonal push", "recovered with several steps",
                          "diagonal_120.yaml"};
  RunSummary fell;
  fell.fell = true;
  fell.fall_time = 1.894;
  fell.foot_collisions = 11;
  StepRecord a, b;
  a.length = 0.726;
  b.length = 0.8171;
  fell.steps = {a, b};
  EXPECT_EQ(PaperTableRow(e, fell),
            "| [Diagonal push](diagonal_120/) | recovered with several steps | fell at 1.89 s | "
            "2: 0.73 0.82 m | 11 |\n");
  RunSummary ok;
  ok.recovered = true;
  EXPECT_EQ(PaperOutcome(ok), "recovered");
  EXPECT_EQ(PaperSteps(ok), "none");
  RunSummary moving;
  EXPECT_EQ(PaperOutcome(moving), "standing, still moving");
}

}  // namespace

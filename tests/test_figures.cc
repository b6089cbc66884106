// Figures and video from runs, through the command line: plots hold the data
// they claim, headless rendering gives the frames asked for and they show the
// robot.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.h"
#include "mstep/render.h"
#include "paper_command.h"
#include "test_util.h"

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

// A run in which no foot swings (postural balance, or standing) has every
// figure; panel (b) says no step was taken.
TEST(Figures, ARunWithoutAStepIsPlottedToo) {
  const std::string dir = Temp("fig_no_step");
  std::string out;
  ASSERT_EQ(Mstep("push --force 40 --duration 0.2 --heading 180 --no-stepping --sim-time 2 "
                  "--set stepping.trigger.d_l=5 --out " +
                      dir,
                  &out),
            0)
      << out;
  ASSERT_EQ(Mstep("plot " + dir, &out), 0) << out;
  for (const char* f : {"fig12.png", "fig12.svg", "cop.png", "cop.svg", "lift_cop.png"})
    EXPECT_GT(fs::file_size(dir + "/" + f), 1000u) << f;
  std::ifstream svg(dir + "/fig12.svg");
  std::stringstream s;
  s << svg.rdbuf();
  EXPECT_NE(s.str().find("no step taken"), std::string::npos);
  // cop's legend gives the indicators' gains the run ran with.
  std::ifstream cop(dir + "/cop.svg");
  std::stringstream c;
  c << cop.rdbuf();
  EXPECT_NE(c.str().find("trigger (5,4)"), std::string::npos);
  EXPECT_NE(c.str().find("target (4,25)"), std::string::npos);
}

// An envelope in which nothing was recovered is drawn too (every limit of
// envelope.csv empty).
TEST(Figures, AnEnvelopeWithNothingRecoveredIsPlotted) {
  const std::string dir = Temp("fig_all_fall");
  std::string out;
  ASSERT_EQ(Mstep("sweep --headings 0,90 --forces 400 --times 0.3 --no-stepping --sim-time 1.5 "
                  "--out " +
                      dir,
                  &out),
            0)
      << out;
  EXPECT_NE(out.find("Recovered: postural balance alone 0 of 2."), std::string::npos) << out;
  EXPECT_GT(fs::file_size(dir + "/envelope.png"), 1000u);
  EXPECT_GT(fs::file_size(dir + "/envelope.svg"), 1000u);
}

TEST(Figures, SweepGivesStepLengthAgainstForce) {
  const std::string dir = Temp("fig_sweep");
  std::string out;
  ASSERT_EQ(Mstep("sweep --forces 70:90:20 --sim-time 3 --out " + dir, &out), 0) << out;
  // Both recovered: the limit is a bound from below, as limits.md marks it.
  EXPECT_NE(out.find("without a failure: ≥ 90 N (the largest swept)"), std::string::npos) << out;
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
  // A folder whose name the shell would split or end: the files are written
  // there all the same.
  const std::string dir = Temp("fig render's");
  const std::string scenario = dir + ".yaml";
  std::ofstream(scenario) << "sim_time: 1.5\nrobot: " MSTEP_SOURCE_DIR
                             "/models/humanoid56.yaml\n"
                             "pushes:\n  - {time: 0.5, duration: 0.2, force: 40, heading_deg: 0}\n";
  std::string out;
  ASSERT_EQ(
      Mstep("render " + mstep::ShellQuote(scenario) +
                " --fps 10 --width 320 --height 240 --keyframes 3 --out " + mstep::ShellQuote(dir),
            &out),
      0)
      << out;
  EXPECT_NE(out.find("15 frames"), std::string::npos) << out;  // 1.5 s at 10 fps
  EXPECT_GT(fs::file_size(dir + "/video.mp4"), 1000u);
  for (const char* f : {"keyframe_1.png", "keyframe_2.png", "keyframe_3.png", "strip.png"})
    ASSERT_TRUE(fs::exists(dir + "/" + f)) << f;  // the last key frame is the last frame
  EXPECT_FALSE(fs::exists(dir + "/keyframe_4.png"));
  std::ifstream js(dir + "/summary.json");
  std::stringstream summary;
  summary << js.rdbuf();
  EXPECT_EQ(summary.str().find("\"wall_time\": 0.0000"), std::string::npos) << summary.str();
  ASSERT_EQ(Mstep("plot " + mstep::ShellQuote(dir), &out), 0) << out;
  EXPECT_GT(fs::file_size(dir + "/fig12.png"), 1000u);
  for (const char* f : {"summary.json", "log.csv", "steps.csv", "scenario.yaml", "controller.yaml"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;  // what ran, as every run folder has it
  // Decode a key frame: the robot in the middle differs from the floor below.
  const std::string raw = dir + "/key.rgb";
  ASSERT_EQ(
      std::system(("ffmpeg -loglevel error -y -i " + mstep::ShellQuote(dir + "/keyframe_1.png") +
                   " -f rawvideo -pix_fmt rgb24 " + mstep::ShellQuote(raw))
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

// The frame asked for is the frame made, beyond a model's own offscreen size
// (MuJoCo's default 640×480 in Menagerie's G1).
TEST(Figures, RenderMakesTheFrameSizeAskedFor) {
  const std::string dir = Temp("fig_render_g1");
  const std::string scenario = dir + ".yaml";
  std::ofstream(scenario) << "sim_time: 0.2\nrobot: " MSTEP_SOURCE_DIR "/models/unitree_g1.yaml\n";
  std::string out;
  ASSERT_EQ(
      Mstep("render " + scenario + " --fps 10 --width 1280 --height 720 --keyframes 1 --out " + dir,
            &out),
      0)
      << out;
  std::string probe;
  FILE* p = popen(("ffprobe -v error -select_streams v:0 -show_entries stream=width,height -of "
                   "csv=p=0 " +
                   dir + "/video.mp4")
                      .c_str(),
                  "r");
  ASSERT_NE(p, nullptr);
  char buf[256];
  while (std::fgets(buf, sizeof(buf), p)) probe += buf;
  pclose(p);
  EXPECT_EQ(probe, "1280,720\n");
}

// ffmpeg's failure is an error with its own first message, in one line; a
// path that looks like an option or an image pattern is a file's all the same.
TEST(Figures, FfmpegFailuresAreOneLineAndPathsAreFiles) {
  const std::vector<unsigned char> rgb(3 * 4 * 4, 128);
  try {
    mstep::WritePng("/no/such/folder/x.png", rgb, 4, 4);
    FAIL() << "no error";
  } catch (const mstep::Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("/no/such/folder/x.png: ffmpeg could not write it: ", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  const std::string dir = Temp("fig_ffmpeg_names");
  fs::create_directories(dir);
  for (const char* name : {"-frame.png", "frame_%d.png"}) {
    mstep::WritePng(dir + "/" + name, rgb, 4, 4);
    EXPECT_TRUE(fs::exists(dir + "/" + name)) << name;
  }
}

// An output folder nothing can be written in is said at once, in one line.
TEST(Figures, RenderToAFolderThatCannotBeWrittenSaysSo) {
  std::string out;
  EXPECT_EQ(Mstep("render " MSTEP_SOURCE_DIR "/scenarios/demo.yaml --out /proc", &out), 2);
  EXPECT_EQ(out,
            "mstep: error: /proc: cannot write in the output folder: No such file or "
            "directory\n");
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
  a.land_time = 1.5;
  b.length = 0.8171;
  b.land_time = 1.7;
  fell.steps = {a, b};
  EXPECT_EQ(PaperTableRow(e, fell),
            "| [Diagonal push](diagonal_120/) | recovered with several steps | fell at 1.89 s | "
            "2: 0.73 0.82 m | 11 |\n");
  // A step that lands after the fall, or never, is not the recovery's.
  StepRecord late, hanging;
  late.length = 2.34;
  late.land_time = 2.7;
  fell.steps = {a, late, hanging};
  EXPECT_EQ(PaperSteps(fell), "1: 0.73 m (1 landed after the fall, 1 in the air at the end)");
  fell.steps = {hanging};
  EXPECT_EQ(PaperSteps(fell), "none (1 in the air at the end)");
  RunSummary ok;
  ok.recovered = true;
  EXPECT_EQ(PaperOutcome(ok), "recovered");
  EXPECT_EQ(PaperSteps(ok), "none");
  RunSummary moving;
  EXPECT_EQ(PaperOutcome(moving), "standing, still moving");
}

}  // namespace

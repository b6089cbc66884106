#include "paper_command.h"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "commands.h"
#include "render_command.h"

namespace mstep {

std::string PaperOutcome(const RunSummary& s) {
  if (s.fell) return fmt::format("fell at {:.2f} s", s.fall_time);
  return s.recovered ? "recovered" : "standing, still moving";
}

std::string PaperSteps(const RunSummary& s) {
  // The steps that landed before any fall; those after it, or still in the
  // air, are counted apart: they are not the recovery's.
  std::string lengths;
  int landed = 0, after_fall = 0, in_air = 0;
  for (const StepRecord& st : s.steps) {
    if (st.land_time < 0) {
      ++in_air;
    } else if (s.fell && st.land_time > s.fall_time) {
      ++after_fall;
    } else {
      ++landed;
      lengths += fmt::format(" {:.2f}", st.length);
    }
  }
  std::string out = landed ? fmt::format("{}:{} m", landed, lengths) : "none";
  std::string extra;
  if (after_fall) extra += fmt::format("{} landed after the fall", after_fall);
  if (in_air) extra += fmt::format("{}{} in the air at the end", extra.empty() ? "" : ", ", in_air);
  return extra.empty() ? out : out + " (" + extra + ")";
}

std::string PaperTableRow(const PaperExperiment& e, const RunSummary& r) {
  return fmt::format("| [{}]({}/) | {} | {} | {} | {} |\n", e.title, e.name, e.paper,
                     PaperOutcome(r), PaperSteps(r), r.foot_collisions);
}

int RunPaper(const std::string& dir, const PaperOptions& o) {
  MakeFolder(dir);
  const std::vector<PaperExperiment> experiments = {
      {"forward_120", "Forward push, 120 N × 0.5 s (Fig. 9a)", "recovered with a step",
       "forward_120.yaml"},
      {"forward_170", "Forward push, 170 N × 0.5 s (Fig. 9b)",
       "recovered; longer step than at 120 N", "forward_170.yaml"},
      {"diagonal_120", "Diagonal push, 120 N × 0.5 s, collision avoidance (Fig. 10a)",
       "recovered with several steps", "diagonal_120.yaml"},
      {"diagonal_120_no_avoidance", "The same push without collision avoidance (Fig. 10b)",
       "the swing foot strikes the support leg; the robot topples", "diagonal_120.yaml", false},
      {"boxes", "Boxes thrown at the trunk (Fig. 11)",
       "survived with steps, including backward ones", "boxes.yaml"},
      {"demo", "Forward push, 80 N × 0.5 s (beyond postural balance here)", "—", "demo.yaml"},
      {"backward_80", "Backward push, 80 N × 0.5 s", "backward steps (Fig. 11)",
       "backward_80.yaml"},
      {"multistep_140", "Backward push, 140 N × 0.5 s", "several steps, then still",
       "multistep_140.yaml"},
      {"sideways_120", "Sideways push, 120 N × 0.5 s", "a crossover step (Sec. III-A)",
       "sideways_120.yaml"},
  };
  std::string table =
      "| experiment | the paper | mstep | steps (lengths) | swing-leg contacts |\n"
      "|---|---|---|---|---|\n";
  std::string figures;
  for (const PaperExperiment& e : experiments) {
    Scenario s = LoadScenario(DataDir() + "/scenarios/" + e.scenario);
    s.options.collision_avoidance = e.collision_avoidance;
    const std::string sub = dir + "/" + e.name;
    const RunSummary r = RunToFolder(s, sub);
    Gnuplot("fig12", sub);
    Gnuplot("cop", sub);
    Gnuplot("lift_cop", sub);
    if (o.video) RenderScenario(s, sub, RenderOptions{});
    fmt::print("{:28s} {}\n", e.name, PaperOutcome(r));
    table += PaperTableRow(e, r);
    figures += fmt::format("### {}\n\n", e.title);
    if (o.video)
      figures += fmt::format("![key frames]({0}/strip.png)\n\n[video]({0}/video.mp4)\n\n", e.name);
    figures += fmt::format(
        "![CoM and swing foot]({0}/fig12.png) ![CoP]({0}/cop.png) ![CoP at lift]({0}/lift_cop.png)"
        "\n\n",
        e.name);
  }

  std::string sweeps;
  if (o.sweeps) {
    SweepOptions so;
    so.quiet = true;
    so.workers = std::max(1u, std::thread::hardware_concurrency());
    so.forces = "40:200:10";
    so.heading = 0;
    const double fwd = Sweep(so, dir + "/sweep_forward");
    sweeps +=
        "## Step length against push force (Fig. 9 as a curve)\n\n"
        "![sweep](sweep_forward/sweep.png)\n\n";
    sweeps +=
        "## Largest push recovered, 0.5 s, every weaker push recovered too\n\n"
        "| heading | with stepping | postural balance only |\n|---|---|---|\n";
    struct Heading {
      double deg;
      const char* name;  // in the table
      const char* slug;  // folder
    };
    const Heading headings[] = {{0, "forward", "forward"},
                                {180, "backward", "backward"},
                                {90, "left", "left"},
                                {-90, "right", "right"},
                                {45, "diagonal, forward-left", "diagonal"}};
    for (const auto& [h, name, slug] : headings) {
      so.heading = h;
      so.stepping = true;
      const double with = h == 0 ? fwd : Sweep(so, dir + fmt::format("/sweep_{}", slug));
      so.stepping = false;
      const double without = Sweep(so, dir + fmt::format("/sweep_{}_in_place", slug));
      auto text = [](double f) { return f >= 0 ? fmt::format("{:.0f} N", f) : "none"; };
      sweeps += fmt::format("| {} | {} | {} |\n", name, text(with), text(without));
      fmt::print("sweep {:24s} stepping {:6s} in place {}\n", name, text(with), text(without));
    }
    sweeps += "\n";
  }

  std::ofstream md(dir + "/report.md");
  md << "# mstep: the paper's experiments, reproduced\n\n"
        "Choi, Lee, Jin & Lee, *Trajectory-Free Reactive Stepping of Humanoid Robots Using "
        "Momentum Control*, Sec. IV, on mstep's 56 kg, 1.50 m, 39-DoF humanoid in MuJoCo. "
        "Each experiment's folder holds its log, summary, steps and figures.\n\n"
     << table << "\n"
     << sweeps << "## Figures\n\n"
     << figures;
  fmt::print("report in {}/report.md\n", dir);
  return 0;
}

}  // namespace mstep

// `mstep paper`: the paper's Sec. IV experiments, run and reported.
#pragma once

#include <string>

#include "mstep/simulation.h"

namespace mstep {

// One of the paper's experiments: a scenario and what the paper reports.
struct PaperExperiment {
  std::string name;  // folder
  std::string title;
  std::string paper;     // what the paper reports
  std::string scenario;  // file under scenarios/
  bool collision_avoidance = true;
};

// The report's words for a run: "recovered", "fell at 1.89 s", "standing,
// still moving"; the steps as "2: 0.50 0.33 m"; the experiment's table row.
std::string PaperOutcome(const RunSummary& s);
std::string PaperSteps(const RunSummary& s);
std::string PaperTableRow(const PaperExperiment& e, const RunSummary& r);

struct PaperOptions {
  bool video = true;   // render each experiment (MP4 and key-frame strip)
  bool sweeps = true;  // force sweeps: step length against force, limits per direction
};

// Runs every experiment into DIR/<name>/ and writes DIR/report.md.
int RunPaper(const std::string& dir, const PaperOptions& options);

}  // namespace mstep

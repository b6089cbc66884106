// mstep._core: the Python bindings, kept thin. Everything here converts
// between Python and the C++ core, whose code does the work; the typed Python
// API is python/mstep/__init__.py.
#include <fmt/format.h>
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "mstep/config.h"
#include "mstep/controller.h"
#include "mstep/envelope.h"
#include "mstep/reach.h"
#include "mstep/simulation.h"
#include "mstep/tune.h"
#include "render_command.h"

namespace nb = nanobind;
using namespace nb::literals;
using namespace mstep;

namespace {

// An mstep::Error is a ValueError, or a FileNotFoundError when a file is missing.
void TranslateErrors(const std::exception_ptr& p, void*) {
  try {
    std::rethrow_exception(p);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find("file not found") != std::string::npos ||
        what.find("cannot open file") != std::string::npos)
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    else
      PyErr_SetString(PyExc_ValueError, e.what());
  }
}

nb::dict StepDict(const StepRecord& s) {
  nb::dict d;
  d["foot"] = SideName(s.foot);
  d["lift_time"] = s.lift_time;
  d["land_time"] = s.land_time;
  d["lift_pos"] = Eigen::Vector2d(s.lift_pos);
  d["land_pos"] = Eigen::Vector2d(s.land_pos);
  d["length"] = s.length;
  d["crossover"] = s.crossover;
  d["lift_cop"] = std::vector<Eigen::Vector2d>{s.lift_cop[0], s.lift_cop[1]};
  d["lift_cop_measured"] =
      std::vector<Eigen::Vector2d>{s.lift_cop_measured[0], s.lift_cop_measured[1]};
  d["lift_contact"] = std::vector<bool>{s.lift_contact[0], s.lift_contact[1]};
  return d;
}

nb::dict SummaryDict(const RunSummary& s) {
  nb::dict d;
  d["fell"] = s.fell;
  d["fall_time"] = s.fall_time;
  d["fall_reason"] = s.fall_reason;
  d["recovered"] = s.recovered;
  d["upright"] = s.upright;
  d["max_trunk_pitch"] = s.max_trunk_pitch;
  d["max_trunk_roll"] = s.max_trunk_roll;
  d["max_trunk_tilt"] = s.max_trunk_tilt;
  d["min_com_height"] = s.min_com_height;
  d["mujoco_warnings"] = s.mujoco_warnings;
  d["timed_out"] = s.timed_out;
  d["unstable"] = s.unstable;
  nb::list steps;
  for (const StepRecord& st : s.steps) steps.append(StepDict(st));
  d["steps"] = steps;
  d["foot_collisions"] = s.foot_collisions;
  d["max_com_speed"] = s.max_com_speed;
  d["initial_com"] = Eigen::Vector3d(s.initial_com);
  d["final_com"] = Eigen::Vector3d(s.final_com);
  d["solver_failures"] = s.solver_failures;
  d["max_root_residual"] = s.max_root_residual;
  d["sim_time"] = s.sim_time;
  d["wall_time"] = s.wall_time;
  return d;
}

// The recorded log as (rows, columns) doubles, owned by the array.
nb::ndarray<nb::numpy, double, nb::ndim<2>> LogArray(const Simulation& sim) {
  const std::size_t cols = LogColumnNames().size();
  auto* rows = new std::vector<double>(sim.LogRows());
  nb::capsule owner(rows, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
  return nb::ndarray<nb::numpy, double, nb::ndim<2>>(rows->data(), {rows->size() / cols, cols},
                                                     owner);
}

std::string ConfigPath(const std::string& path) {
  return path.empty() ? DefaultControllerPath() : path;
}

// A simulation of the scenario that keeps its log in memory, room made for
// the whole run.
std::unique_ptr<Simulation> LoggedSimulation(const Scenario& scenario,
                                             const ControllerConfig& config) {
  auto sim = std::make_unique<Simulation>(scenario, config);
  const double dt = sim->m()->opt.timestep;
  sim->RecordLog(static_cast<std::size_t>(scenario.sim_time / dt) + 600);
  return sim;
}

// Runs a scenario with a config; writes a run folder when out is given.
nb::tuple Run(const Scenario& scenario, const ControllerConfig& config, const std::string& out) {
  std::unique_ptr<Simulation> sim;
  RunSummary summary;
  {
    nb::gil_scoped_release release;
    sim = LoggedSimulation(scenario, config);
    if (!out.empty()) {
      MakeFolder(out);
      WriteScenarioFiles(*sim, out);
      sim->OpenLog(out + "/log.csv");
    }
    summary = sim->Run();
    sim->CloseLog();
    if (!out.empty()) WriteRunOutputs(summary, sim->robot(), out);
  }
  return nb::make_tuple(SummaryDict(summary), LogArray(*sim));
}

// Runs a scenario with a config and renders it to a run folder, as mstep
// render does.
nb::tuple Render(const Scenario& scenario, const ControllerConfig& config, const std::string& out,
                 int width, int height, int fps, int keyframes) {
  std::unique_ptr<Simulation> sim;
  RunSummary summary;
  {
    nb::gil_scoped_release release;
    const RenderOptions options{width, height, fps, keyframes};
    CheckRenderOptions(options);
    sim = LoggedSimulation(scenario, config);
    RenderRun(*sim, out, options, &summary);
  }
  return nb::make_tuple(SummaryDict(summary), LogArray(*sim));
}

// The controller in a caller's MuJoCo loop: a Simulation on the caller's
// model and data, which it keeps alive while it holds their pointers.
class LoopController {
 public:
  LoopController(nb::object model, nb::object data, const Scenario& scenario,
                 const ControllerConfig& config, bool record_log, double log_seconds, bool drive)
      : model_(std::move(model)), data_(std::move(data)) {
    auto* m = reinterpret_cast<mjModel*>(nb::cast<std::uintptr_t>(model_.attr("_address")));
    auto* d = reinterpret_cast<mjData*>(nb::cast<std::uintptr_t>(data_.attr("_address")));
    sim_ = std::make_unique<Simulation>(scenario, config, m, d);
    sim_->SetDrive(drive);
    // Room for 10 s; with log_seconds > 0, the last that many seconds kept
    // (at least a tick, at most the longest run a scenario may ask for).
    const double dt = m->opt.timestep;
    const double seconds = std::min(log_seconds, kMaxSimTime);
    const auto max_rows =
        log_seconds > 0 ? static_cast<std::size_t>(std::max(1.0, std::ceil(seconds / dt - 1e-9)))
                        : 0;
    if (record_log) sim_->RecordLog(static_cast<std::size_t>(10.0 / dt), max_rows);
  }
  void Step() { sim_->Control(); }
  void Reset() { sim_->Reset(); }
  nb::dict Summary() {
    sim_->FinishControl();
    return SummaryDict(sim_->Summary());
  }
  nb::ndarray<nb::numpy, double, nb::ndim<2>> Log() {
    sim_->FinishControl();
    return LogArray(*sim_);
  }
  bool Fallen() const { return sim_->fallen(); }
  bool RunOver() const { return sim_->RunOver(); }
  nb::dict Telemetry() const {
    const Controller& c = sim_->controller();
    const ControllerTelemetry& t = c.telemetry();
    const MomentumInputs& in = c.inputs();
    const MomentumOutputs& o = c.outputs();
    nb::dict d;
    d["phase"] = PhaseName(t.phase);
    d["swing_foot"] = SideName(t.swing);
    d["p_trigger"] = Eigen::Vector2d(t.p_trigger);
    d["p_lift"] = Eigen::Vector2d(t.p_lift);
    d["p_target"] = Eigen::Vector2d(t.p_target);
    d["has_step_target"] = t.has_step_target;
    d["s_des"] = Eigen::Vector2d(t.s_des);
    d["s_proj"] = Eigen::Vector3d(t.s_proj);
    d["r_Gd"] = Eigen::Vector3d(t.r_Gd);
    d["crossover"] = t.crossover;
    d["avoidance_active"] = t.avoidance_active;
    d["ldot_d"] = Eigen::Vector3d(in.ldot_d);
    d["kdot_d"] = Eigen::Vector3d(in.kdot_d);
    d["hdot_a"] = Vector6d(o.hdot_a);
    nb::list forces, cops;
    for (const FootWrench& f : o.feet) {
      forces.append(Eigen::Vector3d(f.force));
      cops.append(Eigen::Vector3d(f.cop));
    }
    d["planned_force"] = forces;
    d["planned_cop"] = cops;
    d["root_residual"] = o.root_residual;
    d["ok"] = o.ok;
    d["com"] = Eigen::Vector3d(sim_->state().com);
    d["l"] = Eigen::Vector3d(sim_->state().l);
    d["k"] = Eigen::Vector3d(sim_->state().k);
    return d;
  }
  int SolverFailures() const { return sim_->controller().solver_failures(); }

 private:
  nb::object model_, data_;  // keep the caller's MjModel and MjData alive
  std::unique_ptr<Simulation> sim_;
};

// The pushes of an envelope: every heading x force x start time x duration.
EnvelopeSpec PushGrid(const std::vector<double>& headings, const std::vector<double>& forces,
                      const std::vector<double>& start_times,
                      const std::vector<double>& durations) {
  EnvelopeSpec spec;
  spec.headings_deg = headings;
  spec.forces = forces;
  spec.start_times = start_times;
  spec.durations = durations;
  return spec;
}

EnvelopeSpec SweepSpec(const std::vector<double>& headings, const std::vector<double>& forces,
                       const std::vector<double>& start_times, const std::vector<double>& durations,
                       const std::vector<bool>& stepping, const std::string& robot,
                       const std::string& controller,
                       const std::vector<std::pair<std::string, std::string>>& gains,
                       double sim_time, int workers) {
  EnvelopeSpec spec = PushGrid(headings, forces, start_times, durations);
  spec.stepping = stepping;
  spec.robot = robot;
  spec.controller = controller;
  spec.gains = gains;
  spec.sim_time = sim_time;
  spec.workers = workers;
  return spec;
}

// MuJoCo's warnings on stderr naming the push, as from the command line (its
// own handler prints them to stdout unnamed and appends them to MUJOCO_LOG.TXT
// in the working folder); the caller's handler is put back.
struct NamedWarnings {
  void (*before)(const char*) = mju_user_warning;
  NamedWarnings() { mju_user_warning = PrintMujocoWarning; }
  ~NamedWarnings() { mju_user_warning = before; }
};

// An EnvelopeRun as numbers, every field, and back: a part of a sweep run
// elsewhere (a cluster's worker) returns its runs so, exactly. The order is
// that of the runs array's columns (kRunColumns), then the robot's mass.
constexpr std::array<const char*, 20> kRunColumns{
    "heading_deg",       "force",          "start_time",          "duration",
    "stepping",          "fell",           "recovered",           "timed_out",
    "fall_time",         "steps",          "crossovers",          "foot_collisions",
    "first_step_length", "max_com_speed",  "max_trunk_pitch",     "max_trunk_roll",
    "max_trunk_tilt",    "min_com_height", "standing_com_height", "unstable"};
constexpr std::size_t kFallTimeColumn = 8;
std::vector<double> RunRow(const EnvelopeRun& r) {
  return {r.heading_deg,
          r.force,
          r.start_time,
          r.duration,
          double(r.stepping),
          double(r.fell),
          double(r.recovered),
          double(r.timed_out),
          r.fall_time,
          double(r.steps),
          double(r.crossovers),
          double(r.foot_collisions),
          r.first_step_length,
          r.max_com_speed,
          r.max_trunk_pitch,
          r.max_trunk_roll,
          r.max_trunk_tilt,
          r.min_com_height,
          r.standing_com_height,
          double(r.unstable),
          r.mass};
}
EnvelopeRun RunOfRow(const std::vector<double>& v) {
  if (v.size() != kRunColumns.size() + 1)
    throw Error(fmt::format("sweep: a part's run: expected {} numbers, got {}",
                            kRunColumns.size() + 1, v.size()));
  EnvelopeRun r;
  std::size_t i = 0;
  for (double* x : {&r.heading_deg, &r.force, &r.start_time, &r.duration}) *x = v[i++];
  for (bool* b : {&r.stepping, &r.fell, &r.recovered, &r.timed_out}) *b = v[i++] != 0;
  r.fall_time = v[i++];
  for (int* n : {&r.steps, &r.crossovers, &r.foot_collisions}) *n = static_cast<int>(v[i++]);
  for (double* x : {&r.first_step_length, &r.max_com_speed, &r.max_trunk_pitch, &r.max_trunk_roll,
                    &r.max_trunk_tilt, &r.min_com_height, &r.standing_com_height})
    *x = v[i++];
  r.unstable = v[i++] != 0;
  r.mass = v[i++];
  return r;
}

// A sweep's runs, all of them, in RunEnvelope's order: its limits, files in
// out if given, and (run columns, runs array, limits array, summary line).
nb::tuple FinishSweep(const EnvelopeSpec& spec, const std::vector<EnvelopeRun>& runs,
                      const std::string& out) {
  std::vector<EnvelopeLimit> limits;
  {
    nb::gil_scoped_release release;
    limits = EnvelopeLimits(spec, runs);
    if (!out.empty()) {
      MakeFolder(out);
      WriteEnvelopeCsv(runs, limits, out);
      WriteEnvelopeConfig(spec, out);
      WriteLimitsTable(LimitsTable(spec, runs, limits), out);
      if (spec.headings_deg.size() > 1) Gnuplot("envelope", out, EnvelopePlotVars(spec, limits));
    }
  }
  // The runs array: RunRow's numbers but the mass, fall_time NaN where no fall.
  auto* table = new std::vector<double>;
  for (const EnvelopeRun& r : runs) {
    std::vector<double> row = RunRow(r);
    row.resize(kRunColumns.size());
    if (!r.fell) row[kFallTimeColumn] = std::nan("");
    table->insert(table->end(), row.begin(), row.end());
  }
  nb::capsule owner(table, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
  nb::ndarray<nb::numpy, double, nb::ndim<2>> runs_array(table->data(),
                                                         {runs.size(), kRunColumns.size()}, owner);
  auto* lim = new std::vector<double>;
  for (const EnvelopeLimit& l : limits) {
    lim->push_back(l.heading_deg);
    lim->push_back(l.stepping >= 0 ? l.stepping : std::nan(""));
    lim->push_back(l.postural >= 0 ? l.postural : std::nan(""));
  }
  nb::capsule lim_owner(lim, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
  nb::ndarray<nb::numpy, double, nb::ndim<2>> lim_array(lim->data(), {limits.size(), 3}, lim_owner);
  return nb::make_tuple(std::vector<std::string>(kRunColumns.begin(), kRunColumns.end()),
                        runs_array, lim_array, EnvelopeSummaryLine(runs, limits));
}

// An envelope sweep, run here on spec.workers threads.
nb::tuple SweepEnvelope(const EnvelopeSpec& spec, const std::string& out) {
  std::vector<EnvelopeRun> runs;
  {
    nb::gil_scoped_release release;
    NamedWarnings named;
    runs = RunEnvelope(spec);
  }
  return FinishSweep(spec, runs, out);
}

// The pushes [first, first + count) of a sweep, as RunRow's numbers.
std::vector<std::vector<double>> SweepPart(const EnvelopeSpec& spec, int first, int count) {
  std::vector<EnvelopeRun> runs;
  {
    nb::gil_scoped_release release;
    NamedWarnings named;
    runs = RunEnvelopePart(spec, first, count);
  }
  std::vector<std::vector<double>> rows;
  rows.reserve(runs.size());
  for (const EnvelopeRun& r : runs) rows.push_back(RunRow(r));
  return rows;
}

// The sweep's parts put together: every push, in order, as SweepPart gave them.
nb::tuple SweepFinish(const EnvelopeSpec& spec, const std::vector<std::vector<double>>& rows,
                      const std::string& out) {
  const int total = EnvelopePushCount(spec);
  if (static_cast<int>(rows.size()) != total)
    throw Error(
        fmt::format("sweep: expected the runs of all {} pushes, got {}", total, rows.size()));
  std::vector<EnvelopeRun> runs;
  runs.reserve(rows.size());
  for (const std::vector<double>& row : rows) runs.push_back(RunOfRow(row));
  return FinishSweep(spec, runs, out);
}

// A spec as sweep_spec's arguments, for the workers that rebuild it.
nb::tuple SweepSpecArgs(const EnvelopeSpec& s) {
  return nb::make_tuple(s.headings_deg, s.forces, s.start_times, s.durations, s.stepping, s.robot,
                        s.controller, s.gains, s.sim_time, s.workers);
}

// A sweep's pushes from a Python function of the spec and a progress function
// (or None), which returns their runs as RunRow's numbers, in order (mstep
// sweep --ray, tune on Ray). A
// Python error is the command's one-line error (exit code 2).
EnvelopeRunner PythonRunner(nb::object fn) {
  auto held = std::make_shared<nb::object>(fn);
  return [held](const EnvelopeSpec& spec, const std::function<void(int, int)>& progress) {
    nb::gil_scoped_acquire acquire;
    std::vector<std::vector<double>> rows;
    try {
      nb::object report =
          progress ? nb::cpp_function([&progress](int done, int total) { progress(done, total); })
                   : nb::none();
      rows = nb::cast<std::vector<std::vector<double>>>((*held)(spec, report));
    } catch (nb::python_error& e) {
      // mstep's own messages name the command; Ray's say what failed.
      const std::string message = MujocoMessageLine(nb::str(e.value()).c_str());
      if (message.rfind("sweep: ", 0) == 0 || message.rfind("tune: ", 0) == 0) throw Error(message);
      throw Error("sweep: --ray: " + nb::cast<std::string>(e.type().attr("__name__")) + ": " +
                  message);
    }
    std::vector<EnvelopeRun> runs;
    for (const std::vector<double>& row : rows) runs.push_back(RunOfRow(row));
    if (static_cast<int>(runs.size()) != EnvelopePushCount(spec))
      throw Error(fmt::format("sweep: --ray: expected the runs of all {} pushes, got {}",
                              EnvelopePushCount(spec), runs.size()));
    return runs;
  };
}

void SetRaySweepRunnerFromPython(nb::object fn) {
  SetRaySweepRunner(fn.is_none() ? EnvelopeRunner{} : PythonRunner(fn));
}

int CliMainFromPython(const std::vector<std::string>& args) {
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  nb::gil_scoped_release release;
  const int code = CliMain(static_cast<int>(argv.size()), argv.data());
  std::fflush(stdout);
  std::fflush(stderr);
  return code;
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "mstep's C++ core; use the mstep package, not this module.";
  nb::register_exception_translator(TranslateErrors);

  m.def("mujoco_version", [] { return std::string(mj_versionString()); });
  m.def("mujoco_header_version", [] { return std::string(MSTEP_MUJOCO_VERSION); });
  m.def("set_data_dir", &SetDataDir);
  m.def("data_dir", &DataDir);
  m.def("default_robot_path", &DefaultRobotPath);
  m.attr("max_sim_time") = kMaxSimTime;
  m.def("default_controller_path", &DefaultControllerPath);
  m.def("log_columns", &LogColumnNames);
  m.def("cli_main", &CliMainFromPython);

  nb::class_<ControllerConfig>(m, "ControllerConfig")
      .def("to_yaml", [](const ControllerConfig& c) { return ToYaml(c); })
      .def("time_scale", &TimeScale, "com_height"_a)
      .def(
          "scaled_to_yaml",
          [](const ControllerConfig& c, double z) { return ToYaml(ScaleTimes(c, z)); },
          "com_height"_a);
  m.def(
      "load_config",
      // The file's errors name the file; the overrides' name `where`.
      [](const std::string& path, const std::vector<std::pair<std::string, std::string>>& o,
         const std::string& where) {
        return WithOverrides(LoadControllerConfig(ConfigPath(path)), o, where);
      },
      "path"_a, "overrides"_a, "where"_a);

  nb::class_<Push>(m, "Push")
      .def(nb::init<>())
      .def_rw("time", &Push::time)
      .def_rw("duration", &Push::duration)
      .def_rw("force", &Push::force)
      .def_rw("heading_deg", &Push::heading_deg)
      .def_rw("body", &Push::body)
      .def_rw("point", &Push::point);
  nb::class_<Box>(m, "Box")
      .def(nb::init<>())
      .def_rw("time", &Box::time)
      .def_rw("mass", &Box::mass)
      .def_rw("size", &Box::size)
      .def_rw("speed", &Box::speed)
      .def_rw("heading_deg", &Box::heading_deg)
      .def_rw("height", &Box::height);
  nb::class_<Scenario>(m, "Scenario")
      .def(nb::init<>())
      .def_rw("robot", &Scenario::robot)
      .def_rw("controller", &Scenario::controller)
      .def_rw("sim_time", &Scenario::sim_time)
      .def_rw("pushes", &Scenario::pushes)
      .def_rw("boxes", &Scenario::boxes)
      .def_rw("gains", &Scenario::gains)
      .def_rw("source", &Scenario::source)
      .def_prop_rw(
          "stepping", [](const Scenario& s) { return s.options.stepping; },
          [](Scenario& s, bool v) { s.options.stepping = v; })
      .def_prop_rw(
          "collision_avoidance", [](const Scenario& s) { return s.options.collision_avoidance; },
          [](Scenario& s, bool v) { s.options.collision_avoidance = v; })
      .def_prop_rw(
          "priority", [](const Scenario& s) { return s.options.priority; },
          [](Scenario& s, const std::string& v) { s.options.priority = v; })
      .def("to_yaml", [](const Scenario& s) { return ToYaml(s); });
  m.def("load_scenario", &LoadScenario, "path"_a, "check_files"_a = true);
  m.def("check_file", &CheckFile, "path"_a, "what"_a);
  m.def("check_scenario", [](const Scenario& s) { CheckScenarioValues(s, s.source); });

  m.def("run", &Run, "scenario"_a, "config"_a, "out"_a);
  m.def("render", &Render, "scenario"_a, "config"_a, "out"_a, "width"_a, "height"_a, "fps"_a,
        "keyframes"_a);
  // A sweep's pushes, as the grid, modes, files, gains, simulated time and
  // workers of mstep sweep; then run here (sweep), or in parts elsewhere
  // (sweep_part: a part's runs as numbers) put together (sweep_finish).
  nb::class_<EnvelopeSpec>(m, "EnvelopeSpec");
  m.def("sweep_spec", &SweepSpec, "headings"_a, "forces"_a, "start_times"_a, "durations"_a,
        "stepping"_a, "robot"_a, "controller"_a, "gains"_a, "sim_time"_a, "workers"_a);
  m.def("sweep", &SweepEnvelope, "spec"_a, "out"_a);
  m.def("sweep_push_count", &EnvelopePushCount, "spec"_a);
  m.def("sweep_part", &SweepPart, "spec"_a, "first"_a, "count"_a);
  m.def("sweep_finish", &SweepFinish, "spec"_a, "runs"_a, "out"_a);
  m.def("sweep_spec_args", &SweepSpecArgs, "spec"_a);
  m.def("set_ray_sweep_runner", &SetRaySweepRunnerFromPython, "runner"_a.none());
  m.def("parse_number_list", &ParseNumberList, "text"_a, "what"_a);
  // mstep tune: the choice, its trials and both sets' counts, the report and
  // the gains as a description's controller: block; files in out if given.
  m.def(
      "tune",
      [](const std::string& robot, const std::string& controller,
         const std::vector<std::string>& candidates, const std::vector<double>& speeds,
         const std::vector<double>& start_times, double min_gain, int workers,
         const std::string& out, nb::object runner) {
        TuneSpec spec;
        spec.robot = robot;
        spec.controller = controller;
        spec.candidates = candidates;
        if (!speeds.empty()) spec.speeds = speeds;
        if (!start_times.empty()) spec.start_times = start_times;
        spec.min_gain = min_gain;
        spec.workers = workers;
        TuneResult r;
        std::string report, yaml;
        {
          nb::gil_scoped_release release;
          r = Tune(spec, {}, runner.is_none() ? EnvelopeRunner{} : PythonRunner(runner));
          report = TuneReport(r);
          yaml = TunedGainsYaml(r);
          if (!out.empty()) {
            MakeFolder(out);
            WriteTuneFiles(r, out);
            Gnuplot("tune", out);
          }
        }
        nb::dict d;
        nb::list chosen, trials;
        for (int i : r.chosen) chosen.append(r.candidates[i].name);
        for (const TuneTrial& t : r.trials) {
          nb::list names;
          for (int i : t.set) names.append(r.candidates[i].name);
          trials.append(nb::make_tuple(names, t.recovered));
        }
        d["chosen"] = chosen;
        d["skipped"] = r.skipped;
        d["not_for_robot"] = r.not_for_robot;
        d["gains"] = r.gains;
        d["trials"] = trials;
        d["tuning"] = nb::make_tuple(RecoveredCount(r.tuning_before),
                                     RecoveredCount(r.tuning_after), r.tuning_before.size());
        d["held_out"] = nb::make_tuple(RecoveredCount(r.held_out_before),
                                       RecoveredCount(r.held_out_after), r.held_out_before.size());
        d["report"] = report;
        d["holds_out"] = HoldsOut(r);
        d["gains_yaml"] = yaml;
        return d;
      },
      "robot"_a, "controller"_a, "candidates"_a, "speeds"_a, "start_times"_a, "min_gain"_a,
      "workers"_a, "out"_a, "runner"_a.none() = nb::none());
  m.def("gain_candidates", [] {
    nb::list out;
    for (const GainCandidate& c : RobotGainCandidates())
      out.append(nb::make_tuple(c.name, c.symptom, c.gains));
    return out;
  });
  // The envelope's limits (as `sweep`'s) of pushes run elsewhere: for each
  // heading, the largest force recovered with every weaker one at every start
  // time and duration (-1: not even the weakest). runs: (heading_deg, force,
  // start_time, duration, recovered).
  m.def(
      "envelope_limits",
      [](const std::vector<double>& headings, const std::vector<double>& forces,
         const std::vector<double>& start_times, const std::vector<double>& durations,
         const std::vector<std::tuple<double, double, double, double, bool>>& runs) {
        const EnvelopeSpec spec = PushGrid(headings, forces, start_times, durations);
        std::vector<EnvelopeRun> rs;
        for (const auto& [heading, force, start, duration, recovered] : runs) {
          EnvelopeRun r;
          r.heading_deg = heading;
          r.force = force;
          r.start_time = start;
          r.duration = duration;
          r.recovered = recovered;
          rs.push_back(r);
        }
        std::vector<double> limits;
        for (const EnvelopeLimit& l : EnvelopeLimits(spec, rs)) limits.push_back(l.stepping);
        return limits;
      },
      "headings"_a, "forces"_a, "start_times"_a, "durations"_a, "runs"_a);

  nb::class_<RobotModel>(m, "RobotModel")
      .def_prop_ro("description_path", [](const RobotModel& r) { return r.description_path; })
      .def_prop_ro("mjcf_path", [](const RobotModel& r) { return r.mjcf_path; })
      .def_prop_ro("mass", [](const RobotModel& r) { return r.mass; })
      .def_prop_ro("nv", [](const RobotModel& r) { return r.nv(); })
      .def_prop_ro("nu", [](const RobotModel& r) { return static_cast<int>(r.m()->nu); })
      .def_prop_ro("default_qpos",
                   [](const RobotModel& r) { return Eigen::VectorXd(r.default_qpos); })
      .def_prop_ro("standing_com_height", [](const RobotModel& r) { return r.standing_com_height; })
      .def_prop_ro("leg_length", [](const RobotModel& r) { return r.leg_length; })
      .def_prop_ro("hip_width", [](const RobotModel& r) { return r.hip_width; })
      .def_prop_ro("sole_friction", [](const RobotModel& r) { return r.sole_friction; })
      .def_prop_ro("default_stance",
                   [](const RobotModel& r) { return Eigen::Vector2d(r.default_stance); })
      .def_prop_ro("default_pose_source", [](const RobotModel& r) { return r.default_pose_source; })
      .def_prop_ro("converted_actuators", [](const RobotModel& r) { return r.converted_actuators; })
      .def_prop_ro("unactuated_joints", [](const RobotModel& r) { return r.unactuated_joints; })
      .def_prop_ro("waist_joints", [](const RobotModel& r) { return r.waist_joints; })
      .def_prop_ro("equality_constraints",
                   [](const RobotModel& r) { return r.equality_constraints; })
      .def_prop_ro("floor_added", [](const RobotModel& r) { return r.floor_added; })
      .def_prop_ro("pelvis_axes",
                   [](const RobotModel& r) { return Eigen::Matrix3d(r.pelvis_axes); })
      .def_prop_ro("trunk_axes", [](const RobotModel& r) { return Eigen::Matrix3d(r.trunk_axes); })
      .def_prop_ro("turned", [](const RobotModel& r) { return r.turned; })
      .def_prop_ro("stood_up", [](const RobotModel& r) { return r.stood_up; })
      .def_prop_ro("floor_moved", [](const RobotModel& r) { return r.floor_moved; })
      .def(
          "sole_reach",
          [](const RobotModel& r, int samples, int climbs, int iterations, std::uint64_t seed) {
            nb::list sides;
            for (const SoleReach& s :
                 LateralSoleReach(r, SoleReachSearch{samples, climbs, iterations, seed})) {
              nb::dict d;
              d["across"] = s.across;
              d["outward"] = s.outward;
              sides.append(d);
            }
            return sides;
          },
          "samples"_a, "climbs"_a, "iterations"_a, "seed"_a)
      .def("check", [](const RobotModel& r) { return CheckReport(r); })
      .def_prop_ro("damped_speed_limit",
                   [](const RobotModel& r) { return Eigen::VectorXd(r.damped_speed_limit); })
      .def_prop_ro(
          "pelvis",
          [](const RobotModel& r) { return std::string(mj_id2name(r.m(), mjOBJ_BODY, r.pelvis)); })
      .def_prop_ro(
          "trunk",
          [](const RobotModel& r) { return std::string(mj_id2name(r.m(), mjOBJ_BODY, r.trunk)); })
      .def_prop_ro("feet", [](const RobotModel& r) {
        nb::list feet;
        for (const FootModel& f : r.feet) {
          nb::dict d;
          d["body"] = f.body_name;
          d["sole_center"] = Eigen::Vector3d(f.sole_center);
          d["sole_size"] = Eigen::Vector2d(f.length, f.width);
          d["sole_rotation"] = Eigen::Matrix3d(f.sole_rotation);
          d["sole_source"] = f.sole_source;
          std::vector<std::string> bodies;
          for (int b : f.bodies) bodies.push_back(mj_id2name(r.m(), mjOBJ_BODY, b));
          d["bodies"] = bodies;
          std::vector<std::string> roll;
          for (int dof : f.ankle_roll_dofs) {
            const char* name = mj_id2name(r.m(), mjOBJ_JOINT, r.m()->dof_jntid[dof]);
            roll.push_back(name ? name : "#" + std::to_string(r.m()->dof_jntid[dof]));
          }
          d["ankle_roll_joints"] = roll;
          std::vector<std::string> toes;
          for (int dof : f.toe_dofs) {
            const int j = r.m()->dof_jntid[dof];
            const char* name = mj_id2name(r.m(), mjOBJ_JOINT, j);
            const std::string joint = name ? name : "#" + std::to_string(j);
            if (toes.empty() || toes.back() != joint) toes.push_back(joint);
          }
          d["toe_joints"] = toes;
          d["ankle_pivot"] = Eigen::Vector2d(f.ankle_pivot);
          d["ankle_torque"] = Eigen::Vector2d(f.ankle_torque);
          feet.append(d);
        }
        return feet;
      });
  m.def("load_robot", [](const std::string& path) { return LoadRobot(path); }, "path"_a);
  m.def("robot_mjcf_xml", &RobotMjcfXml, "path"_a);
  m.def(
      "robot_model_mjb",
      [](const std::string& path) {
        const std::string mjb = RobotModelMjb(path);
        return nb::bytes(mjb.data(), mjb.size());
      },
      "path"_a);

  nb::class_<LoopController>(m, "LoopController")
      .def(nb::init<nb::object, nb::object, const Scenario&, const ControllerConfig&, bool, double,
                    bool>(),
           "model"_a, "data"_a, "scenario"_a, "config"_a, "record_log"_a, "log_seconds"_a,
           "drive"_a = true)
      .def("step", &LoopController::Step)
      .def("reset", &LoopController::Reset)
      .def("summary", &LoopController::Summary)
      .def("log", &LoopController::Log)
      .def("telemetry", &LoopController::Telemetry)
      .def_prop_ro("fallen", &LoopController::Fallen)
      .def_prop_ro("run_over", &LoopController::RunOver)
      .def_prop_ro("solver_failures", &LoopController::SolverFailures);
}

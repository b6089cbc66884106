#include "bench.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "mstep/simulation.h"

namespace mstep {

namespace {
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}
double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[static_cast<std::size_t>(p * (v.size() - 1))];
}
}  // namespace

int RunBench(const BenchOptions& o) {
  Scenario scenario;
  scenario.robot = o.robot.empty() ? DefaultRobotPath() : o.robot;
  scenario.controller = o.controller.empty() ? DefaultControllerPath() : o.controller;
  if (o.samples < 1) throw Error("bench: --samples: expected a whole number >= 1");
  if (!(o.delta_v >= 0) || !std::isfinite(o.delta_v))
    throw Error("bench: --delta-v: expected a finite number >= 0 (m/s)");
  Simulation sim(scenario);
  const mjModel* m = sim.m();
  mjData* d = sim.d();
  constexpr double kPushTime = 0.3, kPushDuration = 0.5;
  const double force = o.delta_v * sim.robot().mass / kPushDuration;
  sim.AddPush(Push{kPushTime, kPushDuration, force, 0.0, "", Eigen::Vector3d::Zero()});

  // One run records the states, and how many of them are in a step.
  std::vector<std::vector<double>> qpos, qvel;
  std::vector<double> times;
  int stepping = 0;
  while (static_cast<int>(times.size()) < o.samples && !sim.fallen()) {
    qpos.emplace_back(d->qpos, d->qpos + m->nq);
    qvel.emplace_back(d->qvel, d->qvel + m->nv);
    times.push_back(d->time);
    sim.Step();
    if (sim.controller().phase() != Phase::kBalance) ++stepping;
  }
  const int n = static_cast<int>(times.size());
  const bool fell = sim.fallen();

  // Replay: the same states through a fresh controller, then through mj_step.
  RobotStateWorkspace ws(sim.robot());
  RobotState state(sim.robot().nv());
  Controller controller(sim.robot(), sim.config(), ControlOptions{});
  MjDataPtr scratch(mj_makeData(m));
  std::vector<double> tick_us(n), state_us(n), step_us(n);
  using Clock = std::chrono::steady_clock;
  auto restore = [&](int i) {
    std::copy(qpos[i].begin(), qpos[i].end(), scratch->qpos);
    std::copy(qvel[i].begin(), qvel[i].end(), scratch->qvel);
    scratch->time = times[i];
  };
  for (int i = 0; i < n; ++i) {
    restore(i);
    mj_step1(m, scratch.get());
    const auto t0 = Clock::now();
    ComputeRobotState(sim.robot(), scratch.get(), &ws, &state);
    const auto t1 = Clock::now();
    controller.Tick(scratch.get(), state, scratch->ctrl);
    const auto t2 = Clock::now();
    state_us[i] = std::chrono::duration<double, std::micro>(t1 - t0).count();
    tick_us[i] = std::chrono::duration<double, std::micro>(t2 - t0).count();
  }
  for (int i = 0; i < n; ++i) {
    restore(i);
    const auto t0 = Clock::now();
    mj_step(m, scratch.get());
    step_us[i] = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  }
  const double tick = Median(tick_us), step = Median(step_us);
  if (o.json) {
    fmt::print(
        "{{\"controller_tick_us\": {:.3f}, \"mj_step_us\": {:.3f}, \"ratio\": {:.3f}, "
        "\"robot_state_us\": {:.3f}, \"controller_tick_p90_us\": {:.3f}, "
        "\"mj_step_p90_us\": {:.3f}, \"samples\": {}, \"stepping_samples\": {}, "
        "\"push_N\": {:.1f}, \"fell\": {}, \"nv\": {}, \"solver_failures\": {}}}\n",
        tick, step, tick / step, Median(state_us), Percentile(tick_us, 0.9),
        Percentile(step_us, 0.9), n, stepping, force, fell ? "true" : "false", m->nv,
        controller.solver_failures());
  } else {
    fmt::print("push               {:.1f} N forward for {} s from {} s (delta v {} m/s)\n", force,
               kPushDuration, kPushTime, o.delta_v);
    fmt::print("samples            {} ({} in a step){}\n", n, stepping,
               fell ? fmt::format("; the robot fell at {:.2f} s, the states up to then",
                                  sim.Summary().fall_time)
                    : "");
    fmt::print("controller tick    {:.2f} us (median; robot state {:.2f} us)\n", tick,
               Median(state_us));
    fmt::print("mj_step            {:.2f} us (median)\n", step);
    fmt::print("ratio tick/step    {:.3f}\n", tick / step);
  }
  return 0;
}

}  // namespace mstep

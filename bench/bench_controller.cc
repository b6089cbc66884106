// Google Benchmark: the controller tick and mj_step of the same model on the
// same recorded states, in one binary, so their ratio means something.
#include <benchmark/benchmark.h>

#include <vector>

#include "mstep/simulation.h"

namespace {

using namespace mstep;

struct Recording {
  std::unique_ptr<Simulation> sim;
  std::vector<std::vector<double>> qpos, qvel;
};

// A forward push with stepping, recorded once (warm-up rollout).
Recording& Recorded() {
  static Recording r = [] {
    Recording rec;
    Scenario s;
    s.robot = DefaultRobotPath();
    s.controller = DefaultControllerPath();
    s.sim_time = 3.0;
    s.pushes.push_back(Push{0.3, 0.5, 120.0, 0.0, "", Eigen::Vector3d::Zero()});
    rec.sim = std::make_unique<Simulation>(s);
    const mjModel* m = rec.sim->m();
    for (int i = 0; i < 2500 && !rec.sim->fallen(); ++i) {
      rec.qpos.emplace_back(rec.sim->d()->qpos, rec.sim->d()->qpos + m->nq);
      rec.qvel.emplace_back(rec.sim->d()->qvel, rec.sim->d()->qvel + m->nv);
      rec.sim->Step();
    }
    return rec;
  }();
  return r;
}

void Restore(const Recording& r, std::size_t i, const mjModel* m, mjData* d) {
  std::copy(r.qpos[i].begin(), r.qpos[i].end(), d->qpos);
  std::copy(r.qvel[i].begin(), r.qvel[i].end(), d->qvel);
  (void)m;
}

// The tick on the recorded states; `bounded`: stage 2 with the motors'
// torque ranges and the joints' ranges (tasks.torque_limits, joint_limit_time).
void ControllerTick(benchmark::State& st, bool bounded) {
  Recording& r = Recorded();
  const RobotModel& robot = r.sim->robot();
  const mjModel* m = robot.m();
  MjDataPtr d(mj_makeData(m));
  RobotStateWorkspace ws(robot);
  RobotState state(robot.nv());
  ControllerConfig config = LoadControllerConfig(DefaultControllerPath());
  if (bounded) {
    config.tasks.torque_limits = true;
    config.tasks.joint_limit_time = 0.05;
  }
  Controller controller(robot, config, ControlOptions{});
  std::size_t i = 0;
  for (auto _ : st) {
    st.PauseTiming();
    Restore(r, i, m, d.get());
    mj_step1(m, d.get());
    i = (i + 1) % r.qpos.size();
    st.ResumeTiming();
    ComputeRobotState(robot, d.get(), &ws, &state);
    controller.Tick(d.get(), state, d->ctrl);
    benchmark::DoNotOptimize(d->ctrl[0]);
  }
}
void BM_ControllerTick(benchmark::State& st) { ControllerTick(st, false); }
void BM_ControllerTickBounded(benchmark::State& st) { ControllerTick(st, true); }
BENCHMARK(BM_ControllerTick);
BENCHMARK(BM_ControllerTickBounded);

void BM_MjStep(benchmark::State& st) {
  Recording& r = Recorded();
  const mjModel* m = r.sim->m();
  MjDataPtr d(mj_makeData(m));
  std::size_t i = 0;
  for (auto _ : st) {
    st.PauseTiming();
    Restore(r, i, m, d.get());
    i = (i + 1) % r.qpos.size();
    st.ResumeTiming();
    mj_step(m, d.get());
    benchmark::DoNotOptimize(d->qacc[0]);
  }
}
BENCHMARK(BM_MjStep);

}  // namespace

BENCHMARK_MAIN();

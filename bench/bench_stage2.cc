// Google Benchmark: stage 2's solve (the joint space reduced by the momentum
// constraint, its bounds an active set of penalty rows) against ProxSuite's
// dense ProxQP on the same problems, posed with the bounds exact: those of a
// recorded push (humanoid56, 120 N forward for 0.5 s, stepping), in their
// order, each QP warm-started from its last solution. The argument `bounded`
// is 0 for the shipped gains (equalities only) and 1 with the motors' torque
// ranges and the joints' ranges (tasks.torque_limits, joint_limit_time
// 0.05 s), as bench_controller's bounded tick.
//
// BM_Stage2Controller times the whole momentum controller (the three stages)
// on the recorded states, so that ProxQP's time on stage 2 alone reads
// against it in one run. BM_Stage2ProxQP reports, over the problems ProxQP
// solves, for its solutions and for the controller's plan: the worst bound
// violation (torque rows in N m, acceleration rows in rad/s²), the worst
// equality residual, how far the plan's objective lies from ProxQP's
// (relative to the objective's size; the worst and the mean) and the plan's
// accelerations from ProxQP's (the largest difference of a dof's, in
// rad/s² or m/s²); and how many it does not solve.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "mstep/momentum_controller.h"
#include "mstep/simulation.h"

#ifdef MSTEP_HAVE_PROXSUITE
#include <proxsuite/proxqp/dense/dense.hpp>
#endif

namespace {

using namespace mstep;

ControllerConfig Config(bool bounded) {
  ControllerConfig config = LoadControllerConfig(DefaultControllerPath());
  if (bounded) {
    config.tasks.torque_limits = true;
    config.tasks.joint_limit_time = 0.05;
  }
  return config;
}

struct Recording {
  std::unique_ptr<Simulation> sim;
  std::vector<std::vector<double>> qpos, qvel;
  std::vector<MomentumInputs> inputs;
  std::vector<JointProblem> problems;
  std::vector<int> bounds_active;  // the bounds the plan held, per problem
};

// Every tick of the push: the state, the momentum controller's inputs and
// stage 2's problem.
const Recording& Recorded(bool bounded) {
  static std::unique_ptr<Recording> recordings[2];
  std::unique_ptr<Recording>& r = recordings[bounded ? 1 : 0];
  if (r) return *r;
  r = std::make_unique<Recording>();
  Scenario s;
  s.robot = DefaultRobotPath();
  s.controller = DefaultControllerPath();
  s.sim_time = 3.0;
  s.pushes.push_back(Push{0.3, 0.5, 120.0, 0.0, "", Eigen::Vector3d::Zero()});
  r->sim = std::make_unique<Simulation>(s, Config(bounded));
  Simulation& sim = *r->sim;
  const RobotModel& robot = sim.robot();
  const int nq = sim.m()->nq, nv = sim.m()->nv;
  // A second momentum controller fed each tick's inputs poses the problem.
  MomentumController stages(robot, sim.controller().config());
  MomentumOutputs out;
  for (int i = 0; i < 3000 && !sim.fallen(); ++i) {
    // The controller ticks on the positions and velocities before the step.
    r->qpos.emplace_back(sim.d()->qpos, sim.d()->qpos + nq);
    r->qvel.emplace_back(sim.d()->qvel, sim.d()->qvel + nv);
    sim.Step();                 // ticks the controller, then steps MuJoCo
    const mjData* d = sim.d();  // its mass matrix and forces still the tick's
    const MomentumInputs& in = sim.controller().inputs();
    stages.Compute(d, sim.state(), in, &out);
    JointProblem p;
    stages.LastJointProblem(d, sim.state(), in, out, &p);
    r->problems.push_back(std::move(p));
    r->bounds_active.push_back(out.bounds_active);
    r->inputs.push_back(in);
  }
  return *r;
}

// The controller's three stages on the recorded states and inputs.
void BM_Stage2Controller(benchmark::State& st) {
  const bool bounded = st.range(0) != 0;
  const Recording& r = Recorded(bounded);
  const RobotModel& robot = r.sim->robot();
  const mjModel* m = robot.m();
  MjDataPtr d(mj_makeData(m));
  RobotStateWorkspace ws(robot);
  RobotState state(robot.nv());
  MomentumController stages(robot, r.sim->controller().config());
  MomentumOutputs out;
  std::size_t i = 0;
  for (auto _ : st) {
    st.PauseTiming();
    std::copy(r.qpos[i].begin(), r.qpos[i].end(), d->qpos);
    std::copy(r.qvel[i].begin(), r.qvel[i].end(), d->qvel);
    mj_step1(m, d.get());
    ComputeRobotState(robot, d.get(), &ws, &state);
    const MomentumInputs& in = r.inputs[i];
    i = (i + 1) % r.inputs.size();
    st.ResumeTiming();
    stages.Compute(d.get(), state, in, &out);
    benchmark::DoNotOptimize(out.ctrl.data());
  }
  st.counters["problems"] = static_cast<double>(r.problems.size());
  st.counters["with_bounds_held"] = static_cast<double>(
      std::count_if(r.bounds_active.begin(), r.bounds_active.end(), [](int b) { return b > 0; }));
}
BENCHMARK(BM_Stage2Controller)->Arg(0)->Arg(1);

#ifdef MSTEP_HAVE_PROXSUITE
double Objective(const JointProblem& p, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(p.H * x) + p.g.dot(x);
}

// The worst violation of l ≤ C x ≤ u over the torque rows, or the others.
double Violation(const JointProblem& p, const Eigen::VectorXd& x, bool torque_rows) {
  const Eigen::VectorXd c = p.C * x;
  double worst = 0;
  for (int i = 0; i < c.size(); ++i) {
    if ((p.torque_row[i] != 0) != torque_rows) continue;
    worst = std::max({worst, p.l[i] - c[i], c[i] - p.u[i]});
  }
  return worst;
}

void BM_Stage2ProxQP(benchmark::State& st) {
  namespace pq = proxsuite::proxqp;
  const bool bounded = st.range(0) != 0;
  const double eps = std::pow(10.0, -static_cast<double>(st.range(1)));
  const Recording& r = Recorded(bounded);
  const int n = static_cast<int>(r.problems.front().g.size());
  // One solver object per number of equalities (the support feet change it).
  std::vector<std::unique_ptr<pq::dense::QP<double>>> qps(n + 1);
  double iterations = 0, solves = 0, not_solved = 0;
  double qp_torque = 0, qp_acc = 0, qp_eq = 0, plan_torque = 0, plan_acc = 0, plan_eq = 0;
  double worst_gap = 0, worst_distance = 0, gaps = 0, compared = 0;
  std::size_t i = 0;
  for (auto _ : st) {
    const JointProblem& p = r.problems[i];
    const int n_eq = static_cast<int>(p.b_eq.size()), n_in = static_cast<int>(p.l.size());
    // ProxQP takes a large number for a side without a bound.
    st.PauseTiming();
    const Eigen::VectorXd l = p.l.cwiseMax(-1e20), u = p.u.cwiseMin(1e20);
    st.ResumeTiming();
    auto& qp = qps[n_eq];
    if (!qp) {
      qp = std::make_unique<pq::dense::QP<double>>(n, n_eq, n_in);
      qp->settings.eps_abs = eps;
      qp->settings.eps_rel = 0;
      qp->settings.initial_guess = pq::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT;
      qp->init(p.H, p.g, p.A_eq, p.b_eq, p.C, l, u);
    } else {
      qp->update(p.H, p.g, p.A_eq, p.b_eq, p.C, l, u);
    }
    qp->solve();
    benchmark::DoNotOptimize(qp->results.x.data());
    st.PauseTiming();
    const Eigen::VectorXd& x = qp->results.x;
    iterations += static_cast<double>(qp->results.info.iter);
    ++solves;
    // Where ProxQP finds no solution (the bounds and the equalities
    // disagree: the penalty then lets the tasks yield), nothing is compared.
    const bool solved = qp->results.info.status == pq::QPSolverOutput::PROXQP_SOLVED;
    if (!solved) ++not_solved;
    if (solved && n_in > 0) {
      qp_torque = std::max(qp_torque, Violation(p, x, true));
      qp_acc = std::max(qp_acc, Violation(p, x, false));
      plan_torque = std::max(plan_torque, Violation(p, p.qacc, true));
      plan_acc = std::max(plan_acc, Violation(p, p.qacc, false));
    }
    if (solved) {
      qp_eq = std::max(qp_eq, (p.A_eq * x - p.b_eq).cwiseAbs().maxCoeff());
      plan_eq = std::max(plan_eq, (p.A_eq * p.qacc - p.b_eq).cwiseAbs().maxCoeff());
      const double f = Objective(p, x), f_plan = Objective(p, p.qacc);
      const double gap = std::abs(f_plan - f) / std::max(std::abs(f), 1e-12);
      worst_gap = std::max(worst_gap, gap);
      gaps += gap;
      ++compared;
      worst_distance = std::max(worst_distance, (p.qacc - x).cwiseAbs().maxCoeff());
    }
    i = (i + 1) % r.problems.size();
    st.ResumeTiming();
  }
  st.counters["problems"] = static_cast<double>(r.problems.size());
  st.counters["mean_iterations"] = iterations / std::max(solves, 1.0);
  st.counters["not_solved"] = not_solved;
  st.counters["qp_torque_violation"] = qp_torque;
  st.counters["qp_acc_violation"] = qp_acc;
  st.counters["qp_eq_residual"] = qp_eq;
  st.counters["plan_torque_violation"] = plan_torque;
  st.counters["plan_acc_violation"] = plan_acc;
  st.counters["plan_eq_residual"] = plan_eq;
  st.counters["plan_objective_gap"] = worst_gap;
  st.counters["plan_mean_objective_gap"] = gaps / std::max(compared, 1.0);
  st.counters["plan_distance"] = worst_distance;  // max |q̈_plan - q̈_ProxQP|
}
BENCHMARK(BM_Stage2ProxQP)->Args({0, 6})->Args({1, 3})->Args({1, 6});
#endif

}  // namespace

BENCHMARK_MAIN();

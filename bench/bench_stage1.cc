// Google Benchmark: stage 1's solver (Lawson-Hanson NNLS) against the QP
// solvers it could be, on the same contact problems: those of a recorded push
// (humanoid56, 120 N forward for 0.5 s, stepping), solved in their order and
// warm-started from the last solution of the same size, as the controller
// does. Each benchmark also reports how far its objective lies above the
// NNLS's (worst_objective_gap, relative to the objective's range).
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "mstep/balance.h"
#include "mstep/momentum_controller.h"
#include "mstep/nnls.h"
#include "mstep/simulation.h"

#ifdef MSTEP_HAVE_PROXSUITE
#include <proxsuite/proxqp/dense/dense.hpp>
#endif

namespace {

using namespace mstep;

struct Problem {
  Eigen::MatrixXd H;
  Eigen::VectorXd g, beta;  // beta: the controller's NNLS solution
};

// The stage 1 problems of every tick of the push, in order.
const std::vector<Problem>& Problems() {
  static const std::vector<Problem> problems = [] {
    Scenario s;
    s.robot = DefaultRobotPath();
    s.controller = DefaultControllerPath();
    s.sim_time = 3.0;
    s.pushes.push_back(Push{0.3, 0.5, 120.0, 0.0, "", Eigen::Vector3d::Zero()});
    Simulation sim(s);
    const RobotModel& robot = sim.robot();
    // A second stage 1 fed each tick's inputs poses the tick's problem.
    MomentumController stages(robot, sim.controller().config());
    MomentumOutputs out;
    out.qacc.setZero(robot.nv());
    out.tau.setZero(robot.nv());
    out.ctrl.setZero(robot.m()->nu);
    std::vector<Problem> p;
    for (int i = 0; i < 3000 && !sim.fallen(); ++i) {
      sim.Step();  // ticks the controller, then steps MuJoCo
      stages.Compute(sim.d(), sim.state(), sim.controller().inputs(), &out);
      Problem q;
      stages.LastContactProblem(&q.H, &q.g, &q.beta);
      if (q.g.size() > 0) p.push_back(std::move(q));
    }
    return p;
  }();
  return problems;
}

double Objective(const Problem& p, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(p.H * x) + p.g.dot(x);
}

// The objective's range on a problem: from 0 (β = 0) down to the optimum.
double Range(const Problem& p) { return std::max(std::abs(Objective(p, p.beta)), 1e-12); }

// Runs `solve(problem, warm, x)` over the problems in order; x starts from
// the last solution of the same size when warm.
template <class Solve>
void OverProblems(benchmark::State& st, Solve solve) {
  const std::vector<Problem>& problems = Problems();
  Eigen::VectorXd x(32), last = Eigen::VectorXd::Zero(32);
  int last_n = 0;
  double worst_gap = 0;
  std::size_t i = 0;
  for (auto _ : st) {
    const Problem& p = problems[i];
    const int n = static_cast<int>(p.g.size());
    const bool warm = n == last_n;
    if (warm)
      x.head(n) = last.head(n);
    else
      x.head(n).setZero();
    solve(p, warm, x.head(n));
    benchmark::DoNotOptimize(x.data());
    st.PauseTiming();
    worst_gap = std::max(worst_gap, (Objective(p, x.head(n)) - Objective(p, p.beta)) / Range(p));
    last.head(n) = x.head(n);
    last_n = n;
    i = (i + 1) % problems.size();
    st.ResumeTiming();
  }
  st.counters["problems"] = static_cast<double>(problems.size());
  st.counters["worst_objective_gap"] = worst_gap;
}

void BM_Stage1Nnls(benchmark::State& st) {
  NnlsSolver nnls(32);
  OverProblems(st, [&](const Problem& p, bool warm, Eigen::Ref<Eigen::VectorXd> x) {
    nnls.Solve(p.H, p.g, x, warm);
  });
}
BENCHMARK(BM_Stage1Nnls);

// MuJoCo's box-constrained QP (a projected Newton method), bounded below by 0.
void BM_Stage1BoxQP(benchmark::State& st) {
  std::vector<mjtNum> R(32 * (32 + 7)), lower(32, 0.0);
  std::vector<int> index(32);
  OverProblems(st, [&](const Problem& p, bool, Eigen::Ref<Eigen::VectorXd> x) {
    mju_boxQP(x.data(), R.data(), index.data(), p.H.data(), p.g.data(),
              static_cast<int>(p.g.size()), lower.data(), nullptr);
  });
}
BENCHMARK(BM_Stage1BoxQP);

#ifdef MSTEP_HAVE_PROXSUITE
// ProxSuite's dense ProxQP with box constraints (0 below, none above), a
// solver object per size: set up on its first problem, then updated and
// warm-started from the given x (or from its own last solution). Its
// tolerance on the residuals is absolute, 10^-k for the argument k: on
// these problems (H up to 1e6 from the priority weight) 1e-9 is not reached
// in its 10000 iterations.
void BM_Stage1ProxQP(benchmark::State& st) {
  namespace pq = proxsuite::proxqp;
  const double eps = std::pow(10.0, -static_cast<double>(st.range(0)));
  std::vector<std::unique_ptr<pq::dense::QP<double>>> qps(33);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(32), inf = Eigen::VectorXd::Constant(32, 1e20);
  double iterations = 0, solves = 0;
  OverProblems(st, [&](const Problem& p, bool warm, Eigen::Ref<Eigen::VectorXd> x) {
    const int n = static_cast<int>(p.g.size());
    auto& qp = qps[n];
    if (!qp) {
      qp = std::make_unique<pq::dense::QP<double>>(n, 0, 0, true);
      qp->settings.eps_abs = eps;
      qp->settings.eps_rel = 0;
      qp->settings.initial_guess = pq::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT;
      qp->init(p.H, p.g, std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt,
               zero.head(n), inf.head(n));
    } else {
      qp->update(p.H, p.g, std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt,
                 zero.head(n), inf.head(n));
    }
    if (warm)
      qp->solve(x, std::nullopt, std::nullopt);
    else
      qp->solve();
    x = qp->results.x;
    iterations += static_cast<double>(qp->results.info.iter);
    ++solves;
  });
  st.counters["mean_iterations"] = iterations / std::max(solves, 1.0);
}
BENCHMARK(BM_Stage1ProxQP)->Arg(6)->Arg(3);
#endif

}  // namespace

BENCHMARK_MAIN();

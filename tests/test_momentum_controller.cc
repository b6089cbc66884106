// The three stages of the momentum controller: constraints met, dynamics
// consistent, commanded accelerations realised by the simulation, no NaN, no
// allocation in the tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <map>
#include <new>
#include <vector>

#include "mstep/balance.h"
#include "mstep/controller.h"
#include "mstep/momentum_controller.h"
#include "test_util.h"

// Counts heap allocations while armed. Eigen allocates through malloc (and
// libstdc++'s operator new calls it too), so malloc itself is wrapped through
// glibc's __libc_malloc; elsewhere, or under a sanitizer (the build defines
// MSTEP_SANITIZED), the test is skipped.
#if defined(__GLIBC__) && !defined(MSTEP_SANITIZED)
#define MSTEP_COUNT_MALLOC 1
#endif
static std::atomic<bool> g_count_allocations{false};
static std::atomic<long> g_allocations{0};
#if defined(MSTEP_COUNT_MALLOC)
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) noexcept {
  if (g_count_allocations.load(std::memory_order_relaxed)) ++g_allocations;
  return __libc_malloc(size);
}
#endif

namespace mstep {
namespace {

class MomentumControllerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sim_ = std::make_unique<Simulation>(test::BaseScenario(2.0));
    config_ = LoadControllerConfig(test::ConfigPath());
  }
  // Steps the quiet standing robot a while.
  void Settle(double seconds) {
    while (sim_->d()->time < seconds) sim_->Step();
  }
  // Settles, then prepares one tick by hand: mj_step1 and the robot state.
  RobotState SettleAndReadState(double seconds) {
    Settle(seconds);
    const RobotModel& robot = sim_->robot();
    mj_step1(robot.m(), sim_->d());
    RobotStateWorkspace ws(robot);
    RobotState s(robot.nv());
    ComputeRobotState(robot, sim_->d(), &ws, &s);
    return s;
  }
  // Postural balance's inputs with a demanding desired rate: forward and
  // sideways, some twist.
  static MomentumInputs DemandingInputs(const RobotModel& robot, const RobotState& s,
                                        const ControllerConfig& config) {
    MomentumInputs in = PosturalBalance(robot, s, config, Priority::kLinear);
    in.ldot_d += Eigen::Vector3d(60, -40, 10);
    in.kdot_d += Eigen::Vector3d(3, -5, 2);
    return in;
  }
  std::unique_ptr<Simulation> sim_;
  ControllerConfig config_;
};

TEST_F(MomentumControllerTest, StageTwoMeetsItsConstraints) {
  RobotState s = SettleAndReadState(0.3);
  const RobotModel& robot = sim_->robot();
  mjData* d = sim_->d();
  const ControllerConfig& config = config_;
  MomentumController mc(robot, config);
  const MomentumInputs in = DemandingInputs(robot, s, config);
  MomentumOutputs out;
  ASSERT_TRUE(mc.Compute(d, s, in, &out));
  Eigen::Map<const Eigen::VectorXd> qvel(d->qvel, robot.nv());
  // Momentum rate realised: A q̈ + Ȧq̇ = ḣ_a (a hard constraint).
  EXPECT_LT((s.A * out.qacc + s.A_dot_qvel - out.hdot_a).norm(), 1e-6 * out.hdot_a.norm());
  // Feet held: J q̈ + J̇q̇ = -K_d v.
  for (const FootState& f : s.feet) {
    const Vector6d a_c = -config.tasks.contact_kd * f.velocity;
    EXPECT_LT((f.jacobian * out.qacc + f.bias - a_c).norm(), 1e-6);
  }
  // Stage 3: the free joint needs no force when stages 1 and 2 agree.
  EXPECT_LT(out.root_residual, 1e-6 * robot.mass * 9.81);
  // Stage 1: each foot's force inside its pyramid and CoP inside its sole.
  const double mu = config.contact.friction;
  for (int side = 0; side < 2; ++side) {
    const FootWrench& fw = out.feet[side];
    EXPECT_GT(fw.force.z(), 0);
    EXPECT_LE(std::abs(fw.force.x()) + std::abs(fw.force.y()), mu * fw.force.z() * (1 + 1e-9));
    const Eigen::Vector3d local =
        s.feet[side].rotation.transpose() * (fw.cop - s.feet[side].position);
    EXPECT_LE(std::abs(local.x()), robot.feet[side].length / 2 + 1e-9);
    EXPECT_LE(std::abs(local.y()), robot.feet[side].width / 2 + 1e-9);
  }
  // Torques within the motor limits.
  for (int a = 0; a < robot.m()->nu; ++a) {
    EXPECT_GE(out.ctrl[a], robot.m()->actuator_ctrlrange[2 * a]);
    EXPECT_LE(out.ctrl[a], robot.m()->actuator_ctrlrange[2 * a + 1]);
  }
}

// The problem LastJointProblem poses (bench/bench_stage2.cc hands it to a QP
// solver) is the one stage 2 solves: the plan is its minimiser, from the KKT
// system solved densely, and with the bounds on, the plan meets them.
TEST_F(MomentumControllerTest, StageTwosPosedProblemIsTheOneItSolves) {
  RobotState s = SettleAndReadState(0.3);
  const RobotModel& robot = sim_->robot();
  const mjData* d = sim_->d();
  MomentumController mc(robot, config_);
  const MomentumInputs in = DemandingInputs(robot, s, config_);
  MomentumOutputs out;
  ASSERT_TRUE(mc.Compute(d, s, in, &out));
  JointProblem p;
  mc.LastJointProblem(d, s, in, out, &p);
  const int n = robot.nv(), n_eq = static_cast<int>(p.b_eq.size());
  EXPECT_EQ(n_eq, 6 + 12);   // the momentum rate and both feet
  EXPECT_EQ(p.C.rows(), 0);  // the shipped gains bound nothing
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + n_eq, n + n_eq);
  K.topLeftCorner(n, n) = p.H;
  K.topRightCorner(n, n_eq) = p.A_eq.transpose();
  K.bottomLeftCorner(n_eq, n) = p.A_eq;
  Eigen::VectorXd rhs(n + n_eq);
  rhs << -p.g, p.b_eq;
  const Eigen::VectorXd x = K.fullPivLu().solve(rhs).head(n);
  EXPECT_LT((x - out.qacc).norm(), 1e-6 * out.qacc.norm());

  // The chest turning at 10 rad/s asks its motor for more than it has.
  ControllerConfig bounded = config_;
  bounded.tasks.torque_limits = true;
  bounded.tasks.joint_limit_time = 0.05;
  const int chest = robot.m()->jnt_dofadr[mj_name2id(robot.m(), mjOBJ_JOINT, "chest")] + 1;
  sim_->d()->qvel[chest] = 10.0;
  mj_step1(robot.m(), sim_->d());
  RobotStateWorkspace ws(robot);
  ComputeRobotState(robot, d, &ws, &s);
  MomentumController mb(robot, bounded);
  const MomentumInputs in_b = PosturalBalance(robot, s, bounded, Priority::kAngular);
  ASSERT_TRUE(mb.Compute(d, s, in_b, &out));
  ASSERT_GE(out.bounds_active, 1);
  mb.LastJointProblem(d, s, in_b, out, &p);
  int torque_rows = 0, binding = 0;
  const Eigen::VectorXd c = p.C * out.qacc;
  for (int i = 0; i < c.size(); ++i) {
    const double range = p.u[i] - p.l[i];
    ASSERT_GT(range, 0);
    torque_rows += p.torque_row[i];
    // Held by a penalty: to a fraction of a percent of the row's range.
    EXPECT_GE(c[i], p.l[i] - 0.005 * range) << i;
    EXPECT_LE(c[i], p.u[i] + 0.005 * range) << i;
    binding += std::min(c[i] - p.l[i], p.u[i] - c[i]) < 0.005 * range;
  }
  EXPECT_EQ(torque_rows, robot.m()->nu);  // every motor of humanoid56 is limited
  EXPECT_GE(binding, 1);                  // the chest's, at least
  EXPECT_LT((p.A_eq * out.qacc - p.b_eq).cwiseAbs().maxCoeff(), 1e-6 * robot.mass * 9.81);
}

TEST_F(MomentumControllerTest, TheMomentumRateAsAnObjectiveIsApproachedAsItsWeightGrows) {
  RobotState s = SettleAndReadState(0.3);
  const RobotModel& robot = sim_->robot();
  mjData* d = sim_->d();
  // The momentum rate's error of stage 2's plan, and the feet's.
  auto plan_errors = [&](bool constraint, double weight) {
    ControllerConfig config = config_;
    config.tasks.momentum_constraint = constraint;
    config.tasks.momentum_weight = weight;
    MomentumController mc(robot, config);
    MomentumOutputs out;
    EXPECT_TRUE(mc.Compute(d, s, DemandingInputs(robot, s, config), &out));
    double feet = 0;
    for (const FootState& f : s.feet) {
      const Vector6d a_c = -config.tasks.contact_kd * f.velocity;
      feet = std::max(feet, (f.jacobian * out.qacc + f.bias - a_c).norm());
    }
    const double momentum = (s.A * out.qacc + s.A_dot_qvel - out.hdot_a).norm() / out.hdot_a.norm();
    return std::make_pair(momentum, feet);
  };
  const auto exact = plan_errors(true, 1.0);
  const auto weak = plan_errors(false, 1.0), firm = plan_errors(false, 1000.0);
  EXPECT_LT(exact.first, 1e-6);
  // As an objective the rate yields to the other tasks, less as its weight grows;
  // the feet stay held exactly.
  EXPECT_GT(weak.first, 1e-3);
  EXPECT_LT(firm.first, 0.1 * weak.first);
  for (const auto& e : {exact, weak, firm}) EXPECT_LT(e.second, 1e-6);
}

TEST_F(MomentumControllerTest, SwingLegTwistIsDampedOnlyWhenAsked) {
  // The left leg swings (the right foot supports alone) with its hip twisting
  // at 2 rad/s. The twist is redundant with the swing-foot pose, so only the
  // leg-twist task says what happens to it: with the task on, stage 2 asks
  // for the task's own PD acceleration.
  Settle(0.3);
  const RobotModel& robot = sim_->robot();
  mjData* d = sim_->d();
  const int hip_twist = robot.feet[0].twist_dofs.front();
  d->qvel[hip_twist] = 2.0;
  mj_step1(robot.m(), d);
  RobotStateWorkspace ws(robot);
  RobotState s(robot.nv());
  ComputeRobotState(robot, d, &ws, &s);
  auto twist_acc = [&](double weight) {
    ControllerConfig config = config_;
    config.tasks.leg_twist_weight = weight;
    config.tasks.posture_weight = 0.0;  // nothing else holds the twist
    config.tasks.leg_twist_kp = 0.0;
    config.tasks.leg_twist_kd = 20.0;
    MomentumController mc(robot, config);
    MomentumInputs in = PosturalBalance(robot, s, config, Priority::kAngular);
    in.support = {false, true};
    in.has_swing = true;
    in.swing = Side::kLeft;
    in.swing_position_d = s.feet[0].position + Eigen::Vector3d(0, 0, 0.05);
    in.swing_rotation_d = s.feet[0].rotation;
    in.swing_velocity_d.setZero();
    in.swing_kp = config.tasks.swing_kp;
    in.swing_kd = config.tasks.swing_kd;
    MomentumOutputs out;
    EXPECT_TRUE(mc.Compute(d, s, in, &out));
    return out.qacc[hip_twist];
  };
  const double on = twist_acc(1e4);
  EXPECT_NEAR(on, -20.0 * 2.0, 0.1 * 40.0);
  // Off, nothing asks for that damping.
  const double off = twist_acc(0.0);
  EXPECT_GT(std::abs(off - on), 5.0);
}

// Stage 2 with its bounds on and off, from one state: the momentum rate and
// the feet are held either way; the plan's torques τ = M q̈ + c (before the
// clamp) are what the bounds act on.
struct BoundedPlans {
  MomentumOutputs clamped, bounded;
};

TEST_F(MomentumControllerTest, BoundedStageTwoPlansWithinTheMotorsRanges) {
  // The chest turning forward at 10 rad/s: its default-pose task asks the
  // chest motor for more than its 120 N·m.
  Settle(0.3);
  const RobotModel& robot = sim_->robot();
  mjData* d = sim_->d();
  const int chest = robot.m()->jnt_dofadr[mj_name2id(robot.m(), mjOBJ_JOINT, "chest")] + 1;
  d->qvel[chest] = 10.0;
  mj_step1(robot.m(), d);
  RobotStateWorkspace ws(robot);
  RobotState s(robot.nv());
  ComputeRobotState(robot, d, &ws, &s);
  BoundedPlans p;
  for (bool bounded : {false, true}) {
    ControllerConfig config = config_;
    config.tasks.torque_limits = bounded;
    config.tasks.joint_limit_time = 0.0;
    MomentumController mc(robot, config);
    const MomentumInputs in = PosturalBalance(robot, s, config, Priority::kAngular);
    MomentumOutputs& out = bounded ? p.bounded : p.clamped;
    ASSERT_TRUE(mc.Compute(d, s, in, &out));  // the first call sizes the outputs
    g_allocations = 0;
    g_count_allocations = true;
    ASSERT_TRUE(mc.Compute(d, s, in, &out));
    g_count_allocations = false;
    EXPECT_EQ(g_allocations.load(), 0);  // the active set allocates nothing
    // Hard constraints hold either way.
    EXPECT_LT((s.A * out.qacc + s.A_dot_qvel - out.hdot_a).norm(), 1e-6 * robot.mass * 9.81);
    for (const FootState& f : s.feet)
      EXPECT_LT((f.jacobian * out.qacc + f.bias + config.tasks.contact_kd * f.velocity).norm(),
                1e-6);
  }
  // Each motor's range (gear 1 on humanoid56).
  auto excess = [&](const MomentumOutputs& out) {
    double worst = 0;
    for (int a = 0; a < robot.m()->nu; ++a) {
      const double tau = out.tau[robot.actuator_dof[a]];
      const double hi = robot.m()->actuator_ctrlrange[2 * a + 1];
      worst = std::max(worst, (std::abs(tau) - hi) / hi);
    }
    return worst;
  };
  // Clamped: the plan asks the chest for more than it has; stage 3 clamps.
  ASSERT_LT(p.clamped.tau[chest], -1.2 * 120.0);
  EXPECT_EQ(p.clamped.bounds_active, 0);
  EXPECT_GE(p.clamped.saturated, 1);
  // Bounded: every planned torque within its range, to the penalty's
  // fraction of a percent, and the chest turned back more gently.
  EXPECT_GE(p.bounded.bounds_active, 1);
  EXPECT_LT(excess(p.bounded), 0.01);
  EXPECT_GT(p.bounded.qacc[chest], p.clamped.qacc[chest]);  // less deceleration asked
  EXPECT_LT(p.bounded.qacc[chest], 0.0);                    // but still slowing it
}

TEST_F(MomentumControllerTest, BoundedStageTwoStopsAJointInsideItsRange) {
  // The left elbow 0.1 rad from its straight stop, straightening at
  // 15 rad/s. With h = 0.05 s the bound asks q̈ ≥ 2 (q_lo - q - q̇ h) / h²
  // = 520 rad/s²; the default-pose task alone brakes less.
  Settle(0.3);
  const RobotModel& robot = sim_->robot();
  mjData* d = sim_->d();
  const int jnt = mj_name2id(robot.m(), mjOBJ_JOINT, "elbow_left");
  const int dof = robot.m()->jnt_dofadr[jnt];
  const double lo = robot.m()->jnt_range[2 * jnt];
  d->qpos[robot.m()->jnt_qposadr[jnt]] = lo + 0.1;
  d->qvel[dof] = -15.0;
  mj_step1(robot.m(), d);
  RobotStateWorkspace ws(robot);
  RobotState s(robot.nv());
  ComputeRobotState(robot, d, &ws, &s);
  const double h = 0.05;
  const double bound = 2.0 * (lo - (lo + 0.1) - (-15.0) * h) / (h * h);
  auto elbow_acc = [&](double joint_limit_time, int* active) {
    ControllerConfig config = config_;
    config.tasks.torque_limits = false;
    config.tasks.joint_limit_time = joint_limit_time;
    MomentumController mc(robot, config);
    const MomentumInputs in = PosturalBalance(robot, s, config, Priority::kAngular);
    MomentumOutputs out;
    EXPECT_TRUE(mc.Compute(d, s, in, &out));
    *active = out.bounds_active;
    return out.qacc[dof];
  };
  int active = 0;
  const double free = elbow_acc(0.0, &active);
  ASSERT_LT(free, 0.9 * bound);  // the task alone would reach the stop
  EXPECT_EQ(active, 0);
  const double held = elbow_acc(h, &active);
  EXPECT_GE(active, 1);
  EXPECT_NEAR(held, bound, 0.01 * bound);
}

TEST_F(MomentumControllerTest, KneeLimitTimeStopsTheKneesAlone) {
  // The left knee and the left elbow each 0.05 rad from their straight stops,
  // straightening at 10 and 40 rad/s: knee_limit_time bounds the knee as
  // joint_limit_time would, and leaves the elbow to the tasks.
  Settle(0.3);
  const RobotModel& robot = sim_->robot();
  const mjModel* m = robot.m();
  mjData* d = sim_->d();
  const int knee = robot.knee_dofs[0];
  const int elbow = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "elbow_left")];
  ASSERT_GE(knee, 0);
  const double h = 0.05;
  std::map<int, double> bound;  // 2 (q_lo - q - q̇ h) / h²
  for (const auto& [dof, speed] : {std::pair{knee, 10.0}, std::pair{elbow, 40.0}}) {
    const int jnt = m->dof_jntid[dof];
    d->qpos[m->jnt_qposadr[jnt]] = m->jnt_range[2 * jnt] + 0.05;
    d->qvel[dof] = -speed;
    bound[dof] = 2.0 * (-0.05 + speed * h) / (h * h);
  }
  mj_step1(m, d);
  RobotStateWorkspace ws(robot);
  RobotState s(robot.nv());
  ComputeRobotState(robot, d, &ws, &s);
  auto plan = [&](double joint_limit_time, double knee_limit_time) {
    ControllerConfig config = config_;
    config.tasks.joint_limit_time = joint_limit_time;
    config.tasks.knee_limit_time = knee_limit_time;
    MomentumController mc(robot, config);
    MomentumOutputs out;
    EXPECT_TRUE(mc.Compute(d, s, PosturalBalance(robot, s, config, Priority::kAngular), &out));
    return std::pair{out.qacc[knee], out.qacc[elbow]};
  };
  const auto [knee_free, elbow_free] = plan(0, 0);
  ASSERT_LT(knee_free, 0.9 * bound[knee]);  // the tasks alone would reach the stops
  ASSERT_LT(elbow_free, 0.9 * bound[elbow]);
  const auto [knee_held, elbow_left] = plan(0, h);
  EXPECT_NEAR(knee_held, bound[knee], 0.01 * bound[knee]);
  EXPECT_LT(elbow_left, 0.9 * bound[elbow]);
  const auto [knee_all, elbow_all] = plan(h, 0);
  EXPECT_NEAR(knee_all, bound[knee], 0.01 * bound[knee]);
  EXPECT_NEAR(elbow_all, bound[elbow], 0.01 * bound[elbow]);
}

TEST_F(MomentumControllerTest, AdmissibleRateKeepsThePriority) {
  RobotState s = SettleAndReadState(0.1);
  const RobotModel& robot = sim_->robot();
  mjData* d = sim_->d();
  const ControllerConfig& config = config_;
  MomentumController mc(robot, config);
  // 300 N backward with no moment is not admissible (CoP far ahead of the toes).
  MomentumInputs in;
  in.ldot_d = Eigen::Vector3d(-300, 0, 0);
  in.kdot_d.setZero();
  MomentumOutputs lin, ang;
  in.priority = Priority::kLinear;
  ASSERT_TRUE(mc.Compute(d, s, in, &lin));
  in.priority = Priority::kAngular;
  ASSERT_TRUE(mc.Compute(d, s, in, &ang));
  const double m = robot.mass;
  const Eigen::Vector3d ldot_lin = lin.hdot_a.head<3>() - m * Eigen::Vector3d(0, 0, -9.81);
  EXPECT_NEAR(lin.hdot_a[0], -300, 1.0);        // linear kept
  EXPECT_GT(std::abs(lin.hdot_a[4]), 20.0);     // angular sacrificed
  EXPECT_LT(ang.hdot_a.tail<3>().norm(), 1.0);  // angular kept
  EXPECT_GT(ang.hdot_a[0], -200);               // linear sacrificed
  (void)ldot_lin;
}

TEST(MomentumControllerAnkle, PlannedCopsStayWhereTheAnklesHoldThem) {
  // humanoid56 with ankle motors of 30 N m, asked for 300 N backward: the
  // CoPs go to the toes, beyond where its ankles hold them, unless stage 1
  // plans within that (contact.ankle_cop_limit); the linear rate kept (the
  // priority), the angular rate it gives up is then the larger.
  const std::string path = test::WeakAnkleRobot("weak_ankles_plan", 30.0);
  Scenario scenario = test::BaseScenario(1.0);
  scenario.robot = path;
  Simulation sim(scenario);
  while (sim.d()->time < 0.3) sim.Step();
  const RobotModel& robot = sim.robot();
  mj_step1(robot.m(), sim.d());
  RobotStateWorkspace ws(robot);
  RobotState s(robot.nv());
  ComputeRobotState(robot, sim.d(), &ws, &s);
  MomentumInputs in;
  in.ldot_d = Eigen::Vector3d(-300, 0, 0);
  in.kdot_d.setZero();
  in.priority = Priority::kLinear;
  ControllerConfig config = LoadControllerConfig(test::ConfigPath());
  MomentumOutputs free_out, held_out, bounded_out;
  ASSERT_TRUE(MomentumController(robot, config).Compute(sim.d(), s, in, &free_out));
  ControllerConfig held_config = config;
  held_config.contact.ankle_cop_limit = true;
  ASSERT_TRUE(MomentumController(robot, held_config).Compute(sim.d(), s, in, &held_out));
  // A plan within the motors' torques plans so too: with the foot held still
  // the support ankle's torque is the sole's wrench, which stage 2 cannot move.
  ControllerConfig bounded_config = config;
  bounded_config.tasks.torque_limits = true;
  ASSERT_TRUE(MomentumController(robot, bounded_config).Compute(sim.d(), s, in, &bounded_out));
  const double half_weight = 0.5 * robot.mass * 9.81;
  for (int side = 0; side < 2; ++side) {
    const FootModel& f = robot.feet[side];
    const SoleRange held = PlannedSole(f, config.contact.sole_margin, half_weight);
    auto along = [&](const MomentumOutputs& out) {  // the CoP along the sole, from its centre
      return (s.feet[side].rotation.transpose() * (out.feet[side].cop - s.feet[side].position)).x();
    };
    EXPECT_GT(along(free_out), held.hi.x() + 0.02) << side;
    EXPECT_LE(along(held_out), held.hi.x() + 1e-9) << side;
    EXPECT_GE(along(held_out), held.lo.x() - 1e-9) << side;
    // Where the ankle holds it: the load's moment about the pivot within the motors'.
    const double moment = (along(held_out) - f.ankle_pivot.x()) * held_out.feet[side].force.z();
    EXPECT_LT(std::abs(moment), 30.0 * 1.05) << side;
    EXPECT_LE(along(bounded_out), held.hi.x() + 1e-9) << side;
    EXPECT_GE(along(bounded_out), held.lo.x() - 1e-9) << side;
  }
  EXPECT_NEAR(held_out.hdot_a[0], -300, 1.0);
  EXPECT_GT(std::abs(held_out.hdot_a[4]), std::abs(free_out.hdot_a[4]) + 5.0);
}

TEST_F(MomentumControllerTest, SimulatedAccelerationFollowsCommandWhileStanding) {
  Settle(0.5);
  const RobotModel& robot = sim_->robot();
  std::vector<double> worst(robot.nv(), 0.0);
  for (int i = 0; i < 200; ++i) {
    sim_->Step();
    const Eigen::VectorXd& commanded = sim_->controller().outputs().qacc;
    Eigen::Map<const Eigen::VectorXd> simulated(sim_->d()->qacc, robot.nv());
    for (int j = 0; j < robot.nv(); ++j)
      worst[j] = std::max(worst[j], std::abs(simulated[j] - commanded[j]));
  }
  // The robot's body (root, legs above the ankles, upper body) moves as
  // commanded; the light feet chatter in MuJoCo's soft contact, so the ankle
  // dofs are left out (their accelerations are large but their motion tiny).
  std::vector<bool> ankle(robot.nv(), false);
  for (const char* name : {"ankle_left", "ankle_right"}) {
    const int j = mj_name2id(robot.m(), mjOBJ_JOINT, name);
    ASSERT_GE(j, 0);
    for (int k = 0; k < 3; ++k) ankle[robot.m()->jnt_dofadr[j] + k] = true;
  }
  for (int j = 0; j < robot.nv(); ++j)
    if (!ankle[j]) EXPECT_LT(worst[j], 0.05) << "dof " << j << ": largest |q̈_sim - q̈_cmd|";
  test::ExpectNoMujocoWarnings(sim_->d());
}

TEST_F(MomentumControllerTest, NonFiniteInputFallsBackWithoutNaN) {
  RobotState s = SettleAndReadState(0.1);
  const RobotModel& robot = sim_->robot();
  mjData* d = sim_->d();
  MomentumController mc(robot, config_);
  MomentumInputs in;
  in.ldot_d = Eigen::Vector3d(std::nan(""), 0, 0);
  MomentumOutputs out;
  EXPECT_FALSE(mc.Compute(d, s, in, &out));
  EXPECT_FALSE(out.ok);
  EXPECT_TRUE(out.ctrl.allFinite());
  // A corrupted state (NaN velocity) also gives finite torques.
  in.ldot_d.setZero();
  s.A_dot_qvel[0] = std::nan("");
  EXPECT_FALSE(mc.Compute(d, s, in, &out));
  EXPECT_TRUE(out.ctrl.allFinite());
}

// Faults injected into each stage: the tick falls back to its PD hold, counts
// the failure, and never sends a NaN.
TEST_F(MomentumControllerTest, NonFiniteStateFallsBackAndIsCounted) {
  RobotState s = SettleAndReadState(0.1);
  const RobotModel& robot = sim_->robot();
  Controller controller(robot, config_, ControlOptions{});
  std::vector<double> ctrl(robot.m()->nu, 0.0);
  controller.Tick(sim_->d(), s, ctrl.data());
  ASSERT_EQ(controller.solver_failures(), 0);
  for (double* bad : {&s.com.x(), &s.qvel[7], &s.l.z()}) {
    const double keep = *bad;
    *bad = std::nan("");
    const int before = controller.solver_failures();
    controller.Tick(sim_->d(), s, ctrl.data());
    EXPECT_EQ(controller.solver_failures(), before + 1);
    EXPECT_FALSE(controller.outputs().ok);
    for (double u : ctrl) EXPECT_TRUE(std::isfinite(u));
    *bad = keep;
  }
  // And back to normal once the state is.
  controller.Tick(sim_->d(), s, ctrl.data());
  EXPECT_TRUE(controller.outputs().ok);
}

TEST_F(MomentumControllerTest, SingularStageTwoFallsBack) {
  const RobotState s = SettleAndReadState(0.1);
  TaskConfig& t = config_.tasks;
  // No objective at all: q̈ is not determined beyond the constraints.
  t.momentum_weight = t.upper_body_weight = t.swing_foot_weight = t.posture_weight = 0;
  t.pelvis_weight = t.leg_twist_weight = t.regularization = 0;
  MomentumController mc(sim_->robot(), config_);
  MomentumInputs in;
  in.ldot_d.setZero();
  in.kdot_d.setZero();
  MomentumOutputs out;
  EXPECT_FALSE(mc.Compute(sim_->d(), s, in, &out));
  EXPECT_TRUE(out.ctrl.allFinite());
  EXPECT_TRUE(out.tau.allFinite());
}

TEST_F(MomentumControllerTest, StageOneWithoutAnAdmissibleSolutionFallsBack) {
  const RobotState s = SettleAndReadState(0.1);
  // A priority weight so large that the least-squares problem overflows: no
  // finite contact forces solve it.
  config_.contact.priority_weight = 1e300;
  MomentumController mc(sim_->robot(), config_);
  MomentumInputs in;
  in.ldot_d = Eigen::Vector3d(1e10, 0, 0);
  in.kdot_d.setZero();
  MomentumOutputs out;
  EXPECT_FALSE(mc.Compute(sim_->d(), s, in, &out));
  EXPECT_TRUE(out.ctrl.allFinite());
}

TEST_F(MomentumControllerTest, TickDoesNotAllocate) {
#if !defined(MSTEP_COUNT_MALLOC)
  GTEST_SKIP() << "malloc counting needs glibc without sanitizers";
#endif
  // The counter sees an ordinary Eigen allocation.
  g_allocations = 0;
  g_count_allocations = true;
  Eigen::VectorXd probe(1000);
  g_count_allocations = false;
  ASSERT_GT(g_allocations.load(), 0);
  probe.setZero();
  // A push that makes the robot step: balance and stepping phases both run.
  sim_->AddPush(Push{0.2, 0.4, 150.0, 30.0, "", Eigen::Vector3d::Zero()});
  for (int i = 0; i < 1500 && !sim_->fallen(); ++i) {
    g_allocations = 0;
    g_count_allocations = true;
    sim_->Step();  // robot state, controller tick, physics
    g_count_allocations = false;
    ASSERT_EQ(g_allocations.load(), 0)
        << "tick " << i << " in " << PhaseName(sim_->controller().phase());
  }
  // The ticks ran, and through a step: the stepping phases were counted too.
  EXPECT_NEAR(sim_->d()->time, 1.5, 1e-9);
  EXPECT_GE(sim_->controller().steps().size(), 1u);
  EXPECT_EQ(sim_->controller().solver_failures(), 0);
}

TEST_F(MomentumControllerTest, BoundedTickDoesNotAllocateNorFail) {
#if !defined(MSTEP_COUNT_MALLOC)
  GTEST_SKIP() << "malloc counting needs glibc without sanitizers";
#endif
  // The same push as above with both kinds of bound on: many rows come and go
  // through the steps, and every tick still solves without allocating.
  ControllerConfig config = config_;
  config.tasks.torque_limits = true;
  config.tasks.joint_limit_time = 0.05;
  Scenario sc = test::BaseScenario(2.0);
  sc.pushes.push_back(Push{0.2, 0.4, 150.0, 30.0, "", Eigen::Vector3d::Zero()});
  Simulation sim(sc, config);
  int most_bounds = 0;
  for (int i = 0; i < 1500 && !sim.fallen(); ++i) {
    g_allocations = 0;
    g_count_allocations = true;
    sim.Step();
    g_count_allocations = false;
    ASSERT_EQ(g_allocations.load(), 0) << "tick " << i;
    most_bounds = std::max(most_bounds, sim.controller().outputs().bounds_active);
    for (int a = 0; a < sim.m()->nu; ++a) ASSERT_TRUE(std::isfinite(sim.d()->ctrl[a]));
  }
  EXPECT_GE(most_bounds, 2);
  EXPECT_EQ(sim.controller().solver_failures(), 0);
}

TEST(MomentumControllerPassive, AJointNoMotorDrivesMovesAsPlanned) {
  // humanoid56 without the motors that twist its upper arms (the shoulders'
  // z): two passive dofs, turned by the forearms' weight and the arms'
  // motion. The plan holds their torque at zero, so it moves them as their
  // dynamics do, and the simulation follows the plan there as everywhere
  // (a plan that drove them would ask for a torque no motor gives). Both
  // solves of stage 2: with the momentum rate a constraint, and an objective.
  const std::string path =
      test::WithoutMotors("passive_shoulder_twist", {"shoulder_left_z", "shoulder_right_z"});
  for (const bool constraint : {true, false}) {
    Scenario scenario = test::PushScenario(60, 0.3, 45, false, 1.5);
    scenario.robot = path;
    if (!constraint)
      scenario.gains = {{"tasks.momentum_constraint", "false"}, {"tasks.momentum_weight", "300"}};
    Simulation sim(scenario);
    const RobotModel& robot = sim.robot();
    ASSERT_EQ(robot.unactuated_joints,
              (std::vector<std::string>{"shoulder_left", "shoulder_right"}));
    std::vector<int> passive;
    for (const char* name : {"shoulder_left", "shoulder_right"})
      passive.push_back(robot.m()->jnt_dofadr[mj_name2id(robot.m(), mjOBJ_JOINT, name)] + 2);
    double worst_tau = 0, worst_passive = 0, fastest = 0;
    long allocations = 0;  // their rows in the tick allocate nothing either
    while (sim.d()->time < scenario.sim_time) {
      g_allocations = 0;
      g_count_allocations = true;
      sim.Step();
      g_count_allocations = false;
      allocations += g_allocations.load();
      if (sim.d()->time < 0.5) continue;
      const MomentumOutputs& out = sim.controller().outputs();
      ASSERT_TRUE(out.ok) << sim.d()->time;
      EXPECT_EQ(out.bounds_active, 0);  // their rows are not bounds
      for (int j : passive) {
        worst_tau = std::max(worst_tau, std::abs(out.tau[j]));
        worst_passive = std::max(worst_passive, std::abs(sim.d()->qacc[j] - out.qacc[j]));
        fastest = std::max(fastest, std::abs(sim.d()->qvel[j]));
      }
    }
#if defined(MSTEP_COUNT_MALLOC)
    EXPECT_EQ(allocations, 0) << constraint;
#endif
    EXPECT_FALSE(sim.fallen()) << constraint;
    EXPECT_GT(fastest, 0.05) << constraint << ": the passive dofs turned (rad/s)";
    // Held at zero torque, the twist moves on its own, as the plan says
    // (measured: 1.5e-4 N m and 0.31 rad/s² at most through the push; a plan
    // that drives them asks up to 1.0 N m, and misses by 44 rad/s²).
    EXPECT_LT(worst_tau, 0.01) << constraint;
    EXPECT_LT(worst_passive, 1.0) << constraint << ": largest |q̈_sim - q̈_plan| of a passive dof";
    test::ExpectNoMujocoWarnings(sim.d());
  }
}

TEST(MomentumControllerPassive, APassiveJointOffItsPoseDoesNotSteerTheJointsItHangsFrom) {
  // The same robot standing, its upper arms twisted 0.4 rad off the pose
  // (passive, nothing turns them back). No pose task is put on a passive
  // dof: one would be met through the joints it hangs from, and swing the
  // shoulders to turn the twist back. They stay near their pose.
  const std::string path =
      test::WithoutMotors("passive_shoulder_twist_off", {"shoulder_left_z", "shoulder_right_z"});
  Scenario scenario = test::BaseScenario(1.0);
  scenario.robot = path;
  Simulation sim(scenario);
  const mjModel* m = sim.robot().m();
  while (sim.d()->time < 0.3) sim.Step();
  std::vector<int> driven;  // the shoulders' x and y dofs
  for (const char* name : {"shoulder_left", "shoulder_right"}) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name);
    // Twist the ball joint 0.4 rad about its z (the passive dof).
    mjtNum* q = sim.d()->qpos + m->jnt_qposadr[j];
    const mjtNum twist[4] = {std::cos(0.2), 0, 0, std::sin(0.2)};
    mjtNum out[4];
    mju_mulQuat(out, q, twist);
    mju_copy4(q, out);
    driven.push_back(m->jnt_dofadr[j]);
    driven.push_back(m->jnt_dofadr[j] + 1);
  }
  double fastest = 0;
  while (sim.d()->time < scenario.sim_time) {
    sim.Step();
    for (int j : driven) fastest = std::max(fastest, std::abs(sim.d()->qvel[j]));
  }
  EXPECT_FALSE(sim.fallen());
  // Measured: 0.001 rad/s at most; with a pose task on the twist, 1.4 rad/s.
  EXPECT_LT(fastest, 0.1) << "the shoulders' fastest driven dof (rad/s)";
}

TEST(MomentumControllerPassive, APassiveJointOnItsStopIsLeftToTheStop) {
  // humanoid56 without its elbow motors, with stage 2's joint bounds on
  // (joint_limit_time): the forearms drop from their 0.3 rad to the elbows'
  // stops at 0. A bound on a passive joint's acceleration could only be met
  // through the joints it hangs from, as a pose task: MuJoCo's limit stops
  // it, and the shoulders stay near their pose.
  const std::string path = test::WithoutMotors("passive_elbows", {"elbow_left", "elbow_right"});
  Scenario scenario = test::BaseScenario(1.5);
  scenario.robot = path;
  scenario.gains = {{"tasks.joint_limit_time", "0.02"}};
  Simulation sim(scenario);
  const mjModel* m = sim.robot().m();
  std::vector<int> shoulders, elbows;
  for (const char* name : {"shoulder_left", "shoulder_right"})
    for (int k = 0; k < 3; ++k)
      shoulders.push_back(m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, name)] + k);
  for (const char* name : {"elbow_left", "elbow_right"})
    elbows.push_back(m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, name)]);
  double fastest = 0;
  while (sim.d()->time < scenario.sim_time) {
    sim.Step();
    for (int j : shoulders) fastest = std::max(fastest, std::abs(sim.d()->qvel[j]));
  }
  EXPECT_FALSE(sim.fallen());
  // Measured: the elbows 2e-5 rad past their stops, the shoulders at most
  // 0.049 rad/s; with the bound on the elbows, they are held 0.017 rad off
  // the stops and the shoulders turn at up to 0.127 rad/s.
  for (int q : elbows) EXPECT_LT(sim.d()->qpos[q], 0.005) << "the forearm rests on its stop";
  EXPECT_LT(fastest, 0.08) << "the shoulders' fastest dof (rad/s)";
}

TEST(MomentumControllerFriction, JointsWithFrictionMoveAsPlanned) {
  // MuJoCo's joint frictionloss is a constraint force, which the inverse
  // dynamics (qfrc_bias, qfrc_passive) leaves out. The Apptronik Apollo's
  // reaches 21 N m at the hips: a joint moving meets it against its motion,
  // and one the plan would move slowly stays stuck. With friction_velocity
  // set, stage 3 adds it in the direction of the planned motion, and each
  // joint's simulated acceleration is nearer the commanded one (measured,
  // over the 100 N backward push and its step: median 2.4 rad/s² without,
  // 0.65 with).
  ASSERT_FALSE(MenagerieDir().empty()) << "mujoco-menagerie is not installed";
  auto tracking_error = [](const std::string& friction_velocity) {
    Scenario s = test::PushScenario(100, 0.5, 180, true, 3.0);
    s.robot = MSTEP_SOURCE_DIR "/models/apptronik_apollo.yaml";
    s.gains = {{"tasks.friction_velocity", friction_velocity}};
    Simulation sim(s);
    const mjModel* m = sim.robot().m();
    std::vector<double> errors;
    while (sim.d()->time < s.sim_time) {
      sim.Step();
      const Eigen::VectorXd& commanded = sim.controller().outputs().qacc;
      for (int j = 6; j < sim.robot().nv(); ++j)
        if (m->dof_frictionloss[j] >= 5.0)  // the hips, knees and torso
          errors.push_back(std::abs(sim.d()->qacc[j] - commanded[j]));
    }
    std::sort(errors.begin(), errors.end());
    return errors[errors.size() / 2];
  };
  const double without = tracking_error("0"), with = tracking_error("0.05");  // median
  EXPECT_LT(with, 0.5 * without);
}

}  // namespace
}  // namespace mstep

// Postural balance and its indicators: the support polygon, the CoP of a
// momentum rate against the CoP of the forces that make it, the capture point
// against a pendulum held there, and the priority's effect on the trunk (hip
// strategy) during the same push.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "mstep/balance.h"
#include "test_util.h"

namespace mstep {
namespace {

RobotState FeetAt(const Eigen::Vector2d& left, const Eigen::Vector2d& right) {
  RobotState s(6);
  const Eigen::Vector2d pos[2] = {left, right};
  for (int side = 0; side < 2; ++side) {
    FootState& f = s.feet[side];
    f.position = Eigen::Vector3d(pos[side].x(), pos[side].y(), 0);
    const double hx = 0.11, hy = 0.045;
    f.corners = {f.position + Eigen::Vector3d(hx, hy, 0), f.position + Eigen::Vector3d(hx, -hy, 0),
                 f.position + Eigen::Vector3d(-hx, -hy, 0),
                 f.position + Eigen::Vector3d(-hx, hy, 0)};
  }
  return s;
}

TEST(SupportPolygon, HullOfBothSoles) {
  const RobotState s = FeetAt({0, 0.1}, {0, -0.1});
  const SupportPolygon both = ComputeSupportPolygon(s, {true, true});
  EXPECT_EQ(both.size, 4);  // two side-by-side soles: one rectangle
  EXPECT_TRUE(both.Contains({0, 0}));
  EXPECT_TRUE(both.Contains({0.10, 0.14}));
  EXPECT_FALSE(both.Contains({0.12, 0}));
  EXPECT_FALSE(both.Contains({0, 0.15}));
  // Scaled to 70 % about the centroid.
  EXPECT_TRUE(both.Contains({0.07, 0}, 0.7));
  EXPECT_FALSE(both.Contains({0.08, 0}, 0.7));
  const SupportPolygon left = ComputeSupportPolygon(s, {true, false});
  EXPECT_EQ(left.size, 4);
  EXPECT_TRUE(left.Contains({0, 0.1}));
  EXPECT_FALSE(left.Contains({0, 0}));
  // Staggered feet: a hexagon.
  const SupportPolygon stagger = ComputeSupportPolygon(FeetAt({0.3, 0.1}, {0, -0.1}), {true, true});
  EXPECT_EQ(stagger.size, 6);
  EXPECT_TRUE(stagger.Contains({0.15, 0}));
}

TEST(DesiredCop, IsTheCopOfTheWrenchThatMakesTheRate) {
  // A force f at a ground point p: l̇ = f + m g, k̇ = (p - r_G) × f.
  const double m = 56, g = 9.81;
  const Eigen::Vector3d com(0.02, -0.03, 0.87);
  const Eigen::Vector3d p(0.1, 0.05, 0.0);
  const Eigen::Vector3d f(-40, 25, 600);
  const Eigen::Vector3d ldot = f + m * Eigen::Vector3d(0, 0, -g);
  const Eigen::Vector3d kdot = (p - com).cross(f);
  const Eigen::Vector2d cop = CopOfMomentumRate(com, ldot, kdot, m, g, 0.0);
  EXPECT_NEAR(cop.x(), p.x(), 1e-12);
  EXPECT_NEAR(cop.y(), p.y(), 1e-12);
  // Eq. 9-10: with l̇ = -d_l l, k̇ = -d_k k.
  RobotState s(6);
  s.com = com;
  s.l = Eigen::Vector3d(10, -5, 1);
  s.k = Eigen::Vector3d(0.5, 2, -1);
  const Eigen::Vector2d pd = DesiredCop(s, m, g, 0.0, IndicatorGains{4, 25});
  const Eigen::Vector2d ref = CopOfMomentumRate(com, -4 * s.l, -25 * s.k, m, g, 0.0);
  EXPECT_NEAR((pd - ref).norm(), 0, 1e-12);
  // A forward momentum puts the desired CoP ahead of the CoM, more so with d_l.
  s.l = Eigen::Vector3d(20, 0, 0);
  s.k.setZero();
  EXPECT_GT(DesiredCop(s, m, g, 0, {2, 2}).x(), com.x());
  EXPECT_GT(DesiredCop(s, m, g, 0, {4, 4}).x(), DesiredCop(s, m, g, 0, {2, 2}).x());
}

TEST(CapturePoint, ALinearInvertedPendulumWithItsCopThereComesToRestOverIt) {
  // ẍ = ω² (x - p), p held at the capture point of the start: the pendulum's
  // divergent part is zero, and it comes to rest over p (Pratt et al. 2006).
  const double g = 9.81, h = 0.87, w = std::sqrt(g / h);
  RobotState s(6);
  s.com = Eigen::Vector3d(0.02, -0.01, h + 0.05);  // ground at 0.05
  s.com_vel = Eigen::Vector3d(0.6, -0.3, 0);
  const Eigen::Vector2d xi = CapturePoint(s, g, 0.05);
  EXPECT_NEAR((xi - (s.com.head<2>() + s.com_vel.head<2>() / w)).norm(), 0, 1e-12);
  // 2 s of the pendulum (RK4), its CoP held at p: where it ends, how fast.
  auto pendulum = [&](const Eigen::Vector2d& p, Eigen::Vector2d* x, Eigen::Vector2d* v) {
    *x = s.com.head<2>();
    *v = s.com_vel.head<2>();
    const double dt = 1e-3;
    auto acc = [&](const Eigen::Vector2d& at) -> Eigen::Vector2d { return w * w * (at - p); };
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector2d k1x = *v, k1v = acc(*x);
      const Eigen::Vector2d k2x = *v + 0.5 * dt * k1v, k2v = acc(*x + 0.5 * dt * k1x);
      const Eigen::Vector2d k3x = *v + 0.5 * dt * k2v, k3v = acc(*x + 0.5 * dt * k2x);
      const Eigen::Vector2d k4x = *v + dt * k3v, k4v = acc(*x + dt * k3x);
      *x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      *v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
  };
  Eigen::Vector2d x, v;
  pendulum(xi, &x, &v);
  EXPECT_LT((x - xi).norm(), 1e-3);
  EXPECT_LT(v.norm(), 5e-3);
  // Held 1 cm short of it, the same pendulum falls on past it.
  const Eigen::Vector2d along = s.com_vel.head<2>().normalized();
  pendulum(xi - 0.01 * along, &x, &v);
  EXPECT_GT((x - xi).dot(along), 0.1);
  EXPECT_GT(v.dot(along), 0.3);
}

struct PushResponse {
  double max_trunk_pitch = 0;  // rad, either way
  double max_com_travel = 0;   // m, horizontal
  double max_angular_momentum = 0;
};

PushResponse RespondTo(Priority priority) {
  Scenario s = test::PushScenario(80, 0.2, 0, false, 2.5);
  s.options.priority = PriorityName(priority);
  Simulation sim(s);
  PushResponse r;
  const Eigen::Vector3d start = sim.state().com;
  while (sim.d()->time < s.sim_time) {
    sim.Step();
    EXPECT_FALSE(sim.fallen());
    r.max_trunk_pitch = std::max(r.max_trunk_pitch, std::abs(sim.TrunkTilt().x()));
    r.max_com_travel = std::max(r.max_com_travel, (sim.state().com - start).head<2>().norm());
    r.max_angular_momentum = std::max(r.max_angular_momentum, sim.state().k.norm());
  }
  return r;
}

TEST(PosturalBalance, LinearPriorityYieldsTheTrunkAngularKeepsItUpright) {
  const PushResponse linear = RespondTo(Priority::kLinear);
  const PushResponse angular = RespondTo(Priority::kAngular);
  RecordProperty("trunk_pitch_linear_deg", std::to_string(linear.max_trunk_pitch * 180 / M_PI));
  RecordProperty("trunk_pitch_angular_deg", std::to_string(angular.max_trunk_pitch * 180 / M_PI));
  // Hip strategy: the trunk bends into the push, the CoM is held closer.
  EXPECT_GT(linear.max_trunk_pitch, 1.5 * angular.max_trunk_pitch);
  EXPECT_GT(linear.max_angular_momentum, 1.5 * angular.max_angular_momentum);
  // Angular priority lets the linear momentum go: the CoM travels farther.
  EXPECT_GT(angular.max_com_travel, 1.3 * linear.max_com_travel);
}

// A trunk bent 0.4 rad at the waist: with k_d = 0 (the paper's) no momentum
// is left to straighten it and it stays bent; with the upright k_d it comes
// back to vertical, the robot standing throughout.
double TrunkPitchAfter(double upright_rate, double seconds) {
  ControllerConfig config = LoadControllerConfig(test::ConfigPath());
  config.momentum.upright_rate = upright_rate;
  Scenario s = test::BaseScenario(seconds);
  s.options.stepping = false;
  Simulation sim(s, config);
  const mjModel* m = sim.m();
  const int waist = mj_name2id(m, mjOBJ_JOINT, "waist");
  double* q = sim.d()->qpos + m->jnt_qposadr[waist];
  q[0] = std::cos(0.2), q[1] = 0, q[2] = std::sin(0.2), q[3] = 0;  // 0.4 rad about y
  mj_forward(m, sim.d());
  const RunSummary r = sim.Run();
  EXPECT_FALSE(r.fell);
  EXPECT_EQ(r.solver_failures, 0);
  return std::abs(sim.TrunkTilt().x());
}

TEST(PosturalBalance, ABentTrunkStraightensUpOnlyWithTheUprightAngularMomentum) {
  EXPECT_GT(TrunkPitchAfter(0.0, 3.0), 0.3);
  EXPECT_LT(TrunkPitchAfter(2.0, 3.0), 0.02);
}

// Unitree H1 has no waist pitch joint: its trunk tilts only with the pelvis,
// on the hips. After a 40 N forward push it stands leaning, unless postural
// balance turns the upper body, pelvis included, back upright.
double H1TrunkPitchAfterAPush(double upright_rate) {
  if (MenagerieDir().empty()) {
    ADD_FAILURE() << "MuJoCo Menagerie's models are not installed: pip install "
                     "'mstep[menagerie]' (scripts/setup.sh does)";
    return 1.0;
  }
  ControllerConfig config = LoadControllerConfig(test::ConfigPath());
  config.momentum.upright_rate = upright_rate;
  Scenario s = test::PushScenario(40, 0.5, 0, true, 5.0);
  s.robot = MSTEP_SOURCE_DIR "/models/unitree_h1.yaml";
  Simulation sim(s, config);
  const RunSummary r = sim.Run();
  EXPECT_FALSE(r.fell) << r.fall_reason;
  EXPECT_TRUE(r.steps.empty());  // the ankles and hips take it: no step
  return std::abs(sim.TrunkTilt().x());
}

TEST(PosturalBalance, APelvisTiltedOnItsHipsStraightensUp) {
  // Turning the upper body's joints back alone left it at 0.11 rad.
  EXPECT_LT(H1TrunkPitchAfterAPush(2.0), 0.02);
}

TEST(PosturalBalance, ThePelvisUprightMomentumTurnsThePelvisBack) {
  const RobotModel robot = LoadRobot(test::RobotPath());
  RobotState s(robot.nv());
  MomentumGains g;
  g.upright_rate = 2.0;
  s.upper_body_turn = 3.0 * Eigen::Matrix3d::Identity();  // a plain inertia, for the direction
  s.pelvis_rotation = Eigen::Matrix3d::Identity();
  EXPECT_EQ(PelvisUprightAngularMomentum(robot, s, g), Eigen::Vector3d::Zero());
  // Pitched forward by 0.2 rad (about +y): turned back about -y at 2 × 0.2 rad/s.
  s.pelvis_rotation = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_TRUE(PelvisUprightAngularMomentum(robot, s, g).isApprox(Eigen::Vector3d(0, -3 * 0.4, 0)));
  // Yaw is not a tilt.
  s.pelvis_rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT(PelvisUprightAngularMomentum(robot, s, g).norm(), 1e-12);
  g.upright_rate = 0.0;
  s.pelvis_rotation = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_EQ(PelvisUprightAngularMomentum(robot, s, g), Eigen::Vector3d::Zero());
}

TEST(PosturalBalance, AWaistBelowThePelvisIsNotTurnedBackByMomentum) {
  // The Booster T1's free joint carries its trunk; its Waist joint turns the
  // legs below it. Its column of A is the momentum of the legs swinging under
  // a trunk held still, not of the upper body turning back over the feet
  // (MuJoCo's subtree momentum of the waist moving with the feet held): the
  // two point opposite ways. The upright momentum leaves the waist out, and
  // keeps the other upper-body joints.
  if (MenagerieDir().empty()) {
    GTEST_FAIL() << "MuJoCo Menagerie's models are not installed: pip install "
                    "'mstep[menagerie]' (scripts/setup.sh does)";
  }
  const RobotModel robot = LoadRobot(MSTEP_SOURCE_DIR "/models/booster_t1.yaml");
  ASSERT_EQ(robot.waist_dofs.size(), 1u);
  const int waist = robot.waist_dofs[0];
  const mjModel* m = robot.m();
  MomentumGains g;
  g.upright_rate = 2.0;
  RobotStateWorkspace ws(robot);
  MjDataPtr d(mj_makeData(m));
  // The upright momentum with one joint turned 0.2 rad from the pose.
  auto upright_with = [&](int dof, RobotState* s) {
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = robot.default_qpos[i];
    for (int i = 0; i < m->nv; ++i) d->qvel[i] = 0;
    if (dof >= 0) d->qpos[m->jnt_qposadr[m->dof_jntid[dof]]] += 0.2;
    mj_forward(m, d.get());
    ComputeRobotState(robot, d.get(), &ws, s);
    return UprightAngularMomentum(robot, *s, g);
  };
  RobotState s(robot.nv());
  const Eigen::Vector3d at_pose = upright_with(-1, &s);
  EXPECT_EQ(upright_with(waist, &s), at_pose);
  const int shoulder = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "Left_Shoulder_Pitch")];
  ASSERT_GE(shoulder, 0);
  RobotState s_arm(robot.nv());
  EXPECT_GT((upright_with(shoulder, &s_arm) - at_pose).norm(), 1e-5);

  // The waist going back at upright_rate × its error, the root moving so that
  // the feet keep still.
  upright_with(waist, &s);
  const double waist_rate = g.upright_rate * s.pose_error[waist];
  ASSERT_NEAR(waist_rate, -0.4, 1e-9);
  RowMatrixXd jac(6, m->nv);
  mj_jacBody(m, d.get(), jac.data(), jac.data() + 3 * m->nv, robot.feet[0].body);
  const Eigen::Matrix<double, 6, 6> J_root = jac.leftCols<6>();
  Eigen::VectorXd qvel = Eigen::VectorXd::Zero(m->nv);
  qvel.head<6>() = J_root.fullPivLu().solve(-jac.col(waist) * waist_rate);
  qvel[waist] = waist_rate;
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = qvel[i];
  mj_forward(m, d.get());
  mj_subtreeVel(m, d.get());
  for (int side = 0; side < 2; ++side) {
    mj_jacBody(m, d.get(), jac.data(), jac.data() + 3 * m->nv, robot.feet[side].body);
    EXPECT_LT((jac * qvel).norm(), 1e-9) << "foot " << side << " moves";
  }
  const Eigen::Vector3d feet_held(d->subtree_angmom + 3 * robot.pelvis);
  const Eigen::Vector3d column = s.A.col(waist).tail<3>() * waist_rate;
  EXPECT_LT(column.dot(feet_held), 0) << column.transpose() << " against " << feet_held.transpose();
}

}  // namespace
}  // namespace mstep

// The robot model's per-tick quantities against MuJoCo's own: centroidal
// momentum, its rate, and the feet's J̇q̇.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "mstep/robot.h"
#include "test_util.h"

namespace mstep {
namespace {

class RobotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    robot_ = LoadRobot(test::RobotPath());
    d_.reset(mj_makeData(robot_.m()));
    ws_ = std::make_unique<RobotStateWorkspace>(robot_);
    state_ = RobotState(robot_.nv());
  }
  // A random pose near the default one, a random velocity, in the air.
  void RandomState(unsigned seed) {
    const mjModel* m = robot_.m();
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < m->nq; ++i) d_->qpos[i] = robot_.default_qpos[i];
    std::vector<double> dq(m->nv);
    for (auto& v : dq) v = 0.3 * n(rng);
    mj_integratePos(m, d_->qpos, dq.data(), 1.0);
    d_->qpos[2] += 1.0;  // clear of the floor
    for (int i = 0; i < m->nv; ++i) d_->qvel[i] = 1.5 * n(rng);
    for (int i = 0; i < m->nu; ++i) d_->ctrl[i] = 20.0 * n(rng);
    mj_forward(m, d_.get());
  }
  // Momentum [l; k] about the CoM from MuJoCo's subtree quantities.
  Vector6d MujocoMomentum(mjData* d) {
    mj_subtreeVel(robot_.m(), d);
    Vector6d h;
    for (int i = 0; i < 3; ++i) {
      h[i] = robot_.mass * d->subtree_linvel[3 * robot_.pelvis + i];
      h[3 + i] = d->subtree_angmom[3 * robot_.pelvis + i];
    }
    return h;
  }
  // State moved by ε along (q̇, q̈), then mj_forward.
  void Advance(const mjData* from, double eps, mjData* to) {
    const mjModel* m = robot_.m();
    mj_copyData(to, m, from);
    mj_integratePos(m, to->qpos, from->qvel, eps);
    for (int i = 0; i < m->nv; ++i) to->qvel[i] = from->qvel[i] + eps * from->qacc[i];
    mj_forward(m, to);
  }

  RobotModel robot_;
  MjDataPtr d_;
  std::unique_ptr<RobotStateWorkspace> ws_;
  RobotState state_;
};

TEST_F(RobotTest, CentroidalMomentumMatchesSubtreeMomentum) {
  for (unsigned seed = 0; seed < 10; ++seed) {
    RandomState(seed);
    ComputeRobotState(robot_, d_.get(), ws_.get(), &state_);
    const Vector6d h = state_.A * state_.qvel;
    const Vector6d ref = MujocoMomentum(d_.get());
    // Both are exact up to rounding: relative 1e-9.
    EXPECT_LT((h - ref).norm(), 1e-9 * (1 + ref.norm())) << "seed " << seed;
    EXPECT_LT((state_.com - Eigen::Map<Eigen::Vector3d>(d_->subtree_com + 3)).norm(), 1e-12);
  }
}

TEST_F(RobotTest, MomentumRateMatchesSimulatedMotion) {
  MjDataPtr plus(mj_makeData(robot_.m())), minus(mj_makeData(robot_.m()));
  for (unsigned seed = 0; seed < 10; ++seed) {
    RandomState(seed);
    ComputeRobotState(robot_, d_.get(), ws_.get(), &state_);
    Eigen::Map<const Eigen::VectorXd> qacc(d_->qacc, robot_.nv());
    const Vector6d rate = state_.A * qacc + state_.A_dot_qvel;
    const double eps = 1e-6;
    Advance(d_.get(), eps, plus.get());
    Advance(d_.get(), -eps, minus.get());
    const Vector6d fd = (MujocoMomentum(plus.get()) - MujocoMomentum(minus.get())) / (2 * eps);
    // Central difference: error O(ε²) plus rounding O(1e-16 h / ε) ~ 1e-8 h.
    EXPECT_LT((rate - fd).norm(), 1e-5 * (1 + fd.norm())) << "seed " << seed;
  }
}

TEST_F(RobotTest, MomentumRateOfFreeFallIsGravityOnly) {
  RandomState(3);
  for (int i = 0; i < robot_.m()->nu; ++i) d_->ctrl[i] = 0;
  mj_forward(robot_.m(), d_.get());
  ComputeRobotState(robot_, d_.get(), ws_.get(), &state_);
  Eigen::Map<const Eigen::VectorXd> qacc(d_->qacc, robot_.nv());
  const Vector6d rate = state_.A * qacc + state_.A_dot_qvel;
  // Passive joint damping moves no momentum: l̇ = m g, k̇ = 0 about the CoM.
  EXPECT_NEAR(rate[2], -robot_.mass * 9.81, 1e-6);
  EXPECT_LT(rate.head<2>().norm(), 1e-6);
  EXPECT_LT(rate.tail<3>().norm(), 1e-6);
}

TEST_F(RobotTest, FootBiasAccelerationMatchesFiniteDifference) {
  MjDataPtr plus(mj_makeData(robot_.m())), minus(mj_makeData(robot_.m()));
  RobotState sp(robot_.nv()), sm(robot_.nv());
  for (unsigned seed = 0; seed < 10; ++seed) {
    RandomState(seed);
    ComputeRobotState(robot_, d_.get(), ws_.get(), &state_);
    const double eps = 1e-6;
    Advance(d_.get(), eps, plus.get());
    Advance(d_.get(), -eps, minus.get());
    ComputeRobotState(robot_, plus.get(), ws_.get(), &sp);
    ComputeRobotState(robot_, minus.get(), ws_.get(), &sm);
    Eigen::Map<const Eigen::VectorXd> qacc(d_->qacc, robot_.nv());
    for (int side = 0; side < 2; ++side) {
      const FootState& f = state_.feet[side];
      const Vector6d acc = f.jacobian * qacc + f.bias;
      // The sole centre is body-fixed, so the difference of its velocity is
      // its acceleration; the angular part likewise.
      const Vector6d fd = (sp.feet[side].velocity - sm.feet[side].velocity) / (2 * eps);
      EXPECT_LT((acc - fd).norm(), 1e-5 * (1 + fd.norm())) << "seed " << seed << " side " << side;
    }
  }
}

TEST_F(RobotTest, LegTwistDofsTurnEachFootAboutTheVertical) {
  const mjModel* m = robot_.m();
  for (int i = 0; i < m->nq; ++i) d_->qpos[i] = robot_.default_qpos[i];
  mj_forward(m, d_.get());
  std::vector<double> jacr(3 * m->nv);
  for (int side = 0; side < 2; ++side) {
    const FootModel& f = robot_.feet[side];
    // This robot: the twist of the hip and of the ankle, nothing else.
    ASSERT_EQ(f.twist_dofs.size(), 2u) << SideName(Side(side));
    mj_jacBody(m, d_.get(), nullptr, jacr.data(), f.body);
    for (int dof : f.twist_dofs) {
      // The foot's angular velocity per unit of this dof: its world axis.
      const Eigen::Vector3d axis(jacr[dof], jacr[m->nv + dof], jacr[2 * m->nv + dof]);
      EXPECT_GT(std::abs(axis.z()), std::cos(25 * M_PI / 180) * axis.norm()) << "dof " << dof;
      // In this leg's chain, not the other's.
      const int body = m->dof_bodyid[dof];
      bool in_chain = false;
      for (int b = f.body; b > 0; b = m->body_parentid[b]) in_chain |= b == body;
      EXPECT_TRUE(in_chain) << "dof " << dof;
    }
  }
  for (int dof : robot_.feet[0].twist_dofs)
    for (int other : robot_.feet[1].twist_dofs) EXPECT_NE(dof, other);
}

TEST_F(RobotTest, ShankRadiusIsThatOfTheLegSegmentAboveEachFoot) {
  // What a swing foot passing in front of a support foot must clear: here the
  // shank capsules of the MJCF, 5 cm.
  const mjModel* m = robot_.m();
  for (int side = 0; side < 2; ++side) {
    const FootModel& f = robot_.feet[side];
    const int shank = mj_name2id(m, mjOBJ_GEOM, side == 0 ? "shank_left" : "shank_right");
    ASSERT_GE(shank, 0);
    EXPECT_EQ(m->geom_bodyid[shank], m->body_parentid[f.body]);
    EXPECT_DOUBLE_EQ(f.shank_radius, m->geom_size[3 * shank]);
    EXPECT_DOUBLE_EQ(f.shank_radius, 0.05);
  }
}

TEST_F(RobotTest, DescriptionErrorsNameFileAndKey) {
  const std::string dir = mstep::test::TempDir();
  auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = dir + "/" + name;
    std::ofstream(path) << text;
    return path;
  };
  const std::string mjcf = MSTEP_SOURCE_DIR "/models/humanoid56.xml";
  const std::string good =
      "mjcf: " + mjcf +
      "\ndefault_pose_key: stand\npelvis: pelvis\ntrunk: chest\n"
      "feet:\n  left: {body: foot_left, sole_center: [0.05, 0, -0.0585], sole_size: [0.22, 0.09]}\n"
      "  right: {body: foot_right, sole_center: [0.05, 0, -0.0585], sole_size: [0.22, 0.09]}\n";
  EXPECT_NO_THROW(LoadRobot(write("good.yaml", good)));
  auto expect_error = [&](const std::string& text, const std::string& needle) {
    const std::string path = write("bad.yaml", text);
    try {
      LoadRobot(path);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(good + "extra: 1\n", "extra: unknown key");
  expect_error(std::string(good).replace(good.find("trunk: chest"), 12, "trunk: nope"),
               "trunk: no body named 'nope'");
  expect_error(std::string(good).replace(good.find("stand"), 5, "sit"), "default_pose_key");
  expect_error(std::string(good).replace(good.find("0.22"), 4, "-0.2"), "feet.left.sole_size");
  expect_error(std::string(good).replace(good.find("0.22"), 4, "abc"), "expected a number");
}

}  // namespace
}  // namespace mstep

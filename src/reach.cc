#include "mstep/reach.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "mstep/config.h"

namespace mstep {
namespace {

constexpr double kHeightTolerance = 0.02;  // m, the sole off its standing height
constexpr double kTiltTolerance = 0.15;    // rad, the sole off flat
constexpr double kWalkStep = 0.005;        // m, the walk's sideways step

// Uniform in [0, 1) and normal, from the 64-bit Mersenne Twister's bits: the
// same numbers on every platform (the standard's distributions are not).
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : bits_(seed) {}
  double Uniform() { return static_cast<double>(bits_() >> 11) * 0x1.0p-53; }
  double Normal() {  // Box-Muller
    const double u = 1.0 - Uniform(), v = Uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * mjPI * v);
  }

 private:
  std::mt19937_64 bits_;
};

// One leg joint: a hinge (one coordinate, its angle) or a ball (three, a
// rotation vector from its standing orientation, within its cone).
struct LegJoint {
  int joint = -1;
  bool ball = false;
  double lo = 0.0, hi = 0.0;  // a hinge's range; a ball's cone is hi
};

class ReachSearch {
 public:
  ReachSearch(const RobotModel& robot, int side)
      : robot_(robot), m_(robot.m()), d_(mj_makeData(m_)), side_(side) {
    q0_ = robot.default_qpos;
    Forward(q0_);
    standing_ = Sole(side_).first;
    other_ = Sole(1 - side_).first;
    // The stance's lateral axis, level, from this sole toward the other.
    toward_ = other_ - standing_;
    toward_.z() = 0;
    toward_.normalize();
    for (int b = robot.feet[side].body; b != robot.pelvis && b > 0; b = m_->body_parentid[b])
      for (int j = m_->body_jntadr[b]; j < m_->body_jntadr[b] + m_->body_jntnum[b]; ++j) {
        const int type = m_->jnt_type[j];
        if (type != mjJNT_HINGE && type != mjJNT_BALL) continue;
        LegJoint lj{j, type == mjJNT_BALL, m_->jnt_range[2 * j], m_->jnt_range[2 * j + 1]};
        if (!m_->jnt_limited[j]) lj.lo = -mjPI, lj.hi = mjPI;
        if (lj.ball && (!m_->jnt_limited[j] || lj.hi <= 0)) lj.hi = mjPI;
        joints_.push_back(lj);
        for (int k = 0; k < (lj.ball ? 3 : 1); ++k) {
          lo_.push_back(lj.ball ? -lj.hi : lj.lo);
          hi_.push_back(lj.hi);
        }
        for (int k = 0; k < (lj.ball ? 3 : 1); ++k) dofs_.push_back(m_->jnt_dofadr[j] + k);
      }
    if (joints_.empty())
      throw Error(robot.description_path + ": feet: the " + SideName(Side(side)) +
                  " foot hangs from no hinge or ball joint below the pelvis");
  }

  // The farthest lateral reach found, toward the other sole (sign +1) or
  // away from it (sign -1), as sign × the offset from its centre.
  double Best(double sign, const SoleReachSearch& search, Draws& draws) {
    // The best feasible poses, best first, as many as there are climbs (ties:
    // the one found first goes first).
    const std::size_t keep = static_cast<std::size_t>(std::max(search.climbs, 1));
    std::vector<std::pair<double, Eigen::VectorXd>> found;
    found.reserve(keep + 1);
    auto consider = [&](const Eigen::VectorXd& x) {
      const std::optional<double> y = Evaluate(x);
      if (!y) return;
      const double value = sign * *y;
      const auto at =
          std::find_if(found.begin(), found.end(), [&](const auto& f) { return f.first < value; });
      if (static_cast<std::size_t>(at - found.begin()) >= keep) return;
      found.emplace(at, value, x);
      if (found.size() > keep) found.pop_back();
    };
    consider(Coordinates(Walk(sign)));
    consider(Coordinates(q0_));
    const int n = static_cast<int>(lo_.size());
    Eigen::VectorXd x(n);
    for (int s = 0; s < search.samples; ++s) {
      for (int k = 0; k < n; ++k) x[k] = lo_[k] + (hi_[k] - lo_[k]) * draws.Uniform();
      consider(x);
    }
    // The standing pose counts (the sole frame is level as the robot stands),
    // so found is never empty; were it, the reach would be where the sole stands.
    if (found.empty()) return sign * Lateral(standing_);
    double best = found.front().first;
    const int climbs = std::min<int>(search.climbs, found.size());
    for (int c = 0; c < climbs; ++c) {
      auto [value, at] = found[c];
      double scale = 0.2;
      for (int it = 0; it < search.iterations; ++it) {
        for (int k = 0; k < n; ++k)
          x[k] = std::clamp(at[k] + scale * draws.Normal(), lo_[k], hi_[k]);
        if (const std::optional<double> y = Evaluate(x); y && sign * *y > value) {
          value = sign * *y;
          at = x;
        }
        scale = std::max(0.005, scale * 0.995);
      }
      best = std::max(best, value);
    }
    return best;
  }

 private:
  // Kinematics at q; with_jacobian: what mj_jac needs besides.
  void Forward(const Eigen::VectorXd& q, bool with_jacobian = false) {
    for (int i = 0; i < m_->nq; ++i) d_->qpos[i] = q[i];
    mj_kinematics(m_, d_.get());
    if (with_jacobian) mj_comPos(m_, d_.get());
  }

  // The sole centre and its frame, world.
  std::pair<Eigen::Vector3d, Eigen::Matrix3d> Sole(int side) const {
    const FootModel& f = robot_.feet[side];
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d_->xmat + 9 * f.body);
    const Eigen::Map<const Eigen::Vector3d> p(d_->xpos + 3 * f.body);
    return {p + R * f.sole_center, R * f.sole_rotation};
  }

  // The pose of coordinates x: the standing pose with the leg's joints set.
  Eigen::VectorXd Pose(const Eigen::VectorXd& x) const {
    Eigen::VectorXd q = q0_;
    int k = 0;
    for (const LegJoint& lj : joints_) {
      const int adr = m_->jnt_qposadr[lj.joint];
      if (!lj.ball) {
        q[adr] = x[k++];
        continue;
      }
      Eigen::Vector3d v = x.segment<3>(k);
      k += 3;
      double angle = v.norm();
      if (angle > lj.hi) v *= lj.hi / angle, angle = lj.hi;
      mjtNum turn[4] = {1, 0, 0, 0}, out[4];
      if (angle > 1e-12) {
        const Eigen::Vector3d axis = v / angle;
        mju_axisAngle2Quat(turn, axis.data(), angle);
      }
      mju_mulQuat(out, q0_.data() + adr, turn);
      for (int i = 0; i < 4; ++i) q[adr + i] = out[i];
    }
    return q;
  }

  // The coordinates of pose q (a ball's turn from its standing orientation
  // as a rotation vector).
  Eigen::VectorXd Coordinates(const Eigen::VectorXd& q) const {
    Eigen::VectorXd x(lo_.size());
    int k = 0;
    for (const LegJoint& lj : joints_) {
      const int adr = m_->jnt_qposadr[lj.joint];
      if (!lj.ball) {
        x[k++] = q[adr];
        continue;
      }
      mjtNum inv[4], rel[4], v[3];
      mju_negQuat(inv, q0_.data() + adr);
      mju_mulQuat(rel, inv, q.data() + adr);
      mju_quat2Vel(v, rel, 1.0);
      for (int i = 0; i < 3; ++i) x[k++] = v[i];
    }
    return x;
  }

  // The sole's lateral offset from the other sole's centre, toward it, at
  // coordinates x; none if the sole is off its height or not flat.
  std::optional<double> Evaluate(const Eigen::VectorXd& x) {
    Forward(Pose(x));
    const auto [p, R] = Sole(side_);
    if (std::abs(p.z() - standing_.z()) > kHeightTolerance || R(2, 2) < std::cos(kTiltTolerance))
      return std::nullopt;
    return Lateral(p);
  }

  // A point's offset from the other sole's centre along the lateral axis,
  // toward and past it.
  double Lateral(const Eigen::Vector3d& p) const { return (p - other_).dot(toward_); }

  // Damped least squares from the standing pose: the sole moved kWalkStep
  // sideways at a time, its height and tilt held, until the leg cannot
  // follow. The last pose that held.
  Eigen::VectorXd Walk(double sign) {
    Eigen::VectorXd q = q0_, held = q0_;
    std::vector<mjtNum> jacp(3 * m_->nv), jacr(3 * m_->nv), v(m_->nv, 0.0);
    const int n = static_cast<int>(dofs_.size());
    Eigen::Matrix<double, 4, Eigen::Dynamic> J(4, n);
    double goal = Lateral(standing_);
    for (int step = 0; step < 200; ++step) {
      goal += sign * kWalkStep;
      Eigen::Vector4d err = Eigen::Vector4d::Constant(1.0);
      for (int it = 0; it < 50; ++it) {
        Forward(q, true);
        const auto [p, R] = Sole(side_);
        const Eigen::Vector3d normal = R.col(2);
        err << Lateral(p) - goal, p.z() - standing_.z(), normal.x(), normal.y();
        if (err.cwiseAbs().maxCoeff() < 1e-4) break;
        mj_jac(m_, d_.get(), jacp.data(), jacr.data(), p.data(), robot_.feet[side_].body);
        for (int k = 0; k < n; ++k) {
          const int dof = dofs_[k];
          const Eigen::Vector3d w(jacr[dof], jacr[m_->nv + dof], jacr[2 * m_->nv + dof]);
          const Eigen::Vector3d dn = w.cross(normal);  // the normal turning at w
          const Eigen::Vector3d dp(jacp[dof], jacp[m_->nv + dof], jacp[2 * m_->nv + dof]);
          J.col(k) << dp.dot(toward_), dp.z(), dn.x(), dn.y();
        }
        const Eigen::Matrix4d JJt = J * J.transpose() + 1e-6 * Eigen::Matrix4d::Identity();
        const Eigen::VectorXd dq = J.transpose() * JJt.ldlt().solve(-err);
        for (int k = 0; k < n; ++k) v[dofs_[k]] = dq[k];
        mj_integratePos(m_, q.data(), v.data(), 1.0);
        q = Pose(Clamp(Coordinates(q)));
      }
      if (err.cwiseAbs().maxCoeff() > 1e-3) break;
      held = q;
    }
    return held;
  }

  Eigen::VectorXd Clamp(Eigen::VectorXd x) const {
    for (int k = 0; k < x.size(); ++k) x[k] = std::clamp(x[k], lo_[k], hi_[k]);
    return x;
  }

  const RobotModel& robot_;
  const mjModel* m_;
  MjDataPtr d_;
  int side_;
  Eigen::VectorXd q0_;
  Eigen::Vector3d standing_, other_;
  Eigen::Vector3d toward_ = Eigen::Vector3d::UnitY();
  std::vector<LegJoint> joints_;
  std::vector<double> lo_, hi_;
  std::vector<int> dofs_;
};

}  // namespace

std::array<SoleReach, 2> LateralSoleReach(const RobotModel& robot, const SoleReachSearch& search) {
  if (search.samples < 0 || search.climbs < 0 || search.iterations < 0)
    throw Error("sole_reach: samples, climbs and iterations must be 0 or more");
  Draws draws(search.seed);
  std::array<SoleReach, 2> reach;
  for (int side = 0; side < 2; ++side) {
    ReachSearch s(robot, side);
    reach[side].across = s.Best(+1.0, search, draws);
    reach[side].outward = s.Best(-1.0, search, draws);
  }
  return reach;
}

}  // namespace mstep

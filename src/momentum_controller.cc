#include "mstep/momentum_controller.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace mstep {

MomentumController::MomentumController(const RobotModel& robot, const ControllerConfig& config)
    : robot_(robot),
      config_(config),
      nv_(robot.nv()),
      Phi_(6, 32),
      WPhi_(6, 32),
      H1_(32, 32),
      g1_(32),
      beta_(32),
      nnls_(32),
      H2_(nv_, nv_),
      Jc_(18, nv_),
      Y_(nv_, 18),
      g2_(nv_),
      bc_(18),
      qacc0_(nv_),
      lambda_(18),
      pd_(nv_),
      tmp_nv_(robot.m()->nv),
      llt_(nv_),
      llt_s_{Eigen::LLT<Eigen::MatrixXd>(6), Eigen::LLT<Eigen::MatrixXd>(12),
             Eigen::LLT<Eigen::MatrixXd>(18)},
      S_{Eigen::MatrixXd(6, 6), Eigen::MatrixXd(12, 12), Eigen::MatrixXd(18, 18)},
      Mqacc_(robot.m()->nv) {
  const double mu = config_.contact.friction;

  const double norm = std::sqrt(1 + mu * mu);
  edges_ = {Eigen::Vector3d(mu, 0, 1) / norm, Eigen::Vector3d(-mu, 0, 1) / norm,
            Eigen::Vector3d(0, mu, 1) / norm, Eigen::Vector3d(0, -mu, 1) / norm};
  Mqacc_.setZero();
  tmp_nv_.setZero();
}

bool MomentumController::Compute(const mjData* d, const RobotState& state, const MomentumInputs& in,
                                 MomentumOutputs* out) {
  if (out->qacc.size() != nv_) {  // first use: size once
    out->qacc.setZero(nv_);
    out->tau.setZero(nv_);
    out->ctrl.setZero(robot_.m()->nu);
  }
  out->ok = in.ldot_d.allFinite() && in.kdot_d.allFinite() && SolveContactForces(state, in, out) &&
            SolveJointAccelerations(d, state, in, out) && ComputeTorques(d, state, out);
  if (!out->ok) FallbackCommand(d, out);
  return out->ok;
}

// Stage 1: corner forces β >= 0 on each support sole's friction pyramid, so
// that every force is in its cone and every CoP in its sole, with the wrench
// Φβ closest to [l̇_d - m g; k̇_d] under the priority weighting.
bool MomentumController::SolveContactForces(const RobotState& s, const MomentumInputs& in,
                                            MomentumOutputs* out) {
  const double m = robot_.mass;
  const Eigen::Vector3d mg =
      m * Eigen::Vector3d(robot_.m()->opt.gravity[0], robot_.m()->opt.gravity[1],
                          robot_.m()->opt.gravity[2]);
  n_beta_ = 0;
  for (int side = 0; side < 2; ++side) {
    beta_offset_[side] = -1;
    if (!in.support[side]) continue;
    beta_offset_[side] = n_beta_;
    // The sole shrunk by the margin: a CoP planned on the very edge tips the foot.
    const FootState& fs = s.feet[side];
    const FootModel& fm = robot_.feet[side];
    const double m = config_.contact.sole_margin;
    for (int c = 0; c < 4; ++c) {
      Eigen::Vector3d offset = fm.corners[c] - fm.sole_center;  // foot frame
      offset.x() -= std::copysign(std::min(m, std::abs(offset.x())), offset.x());
      offset.y() -= std::copysign(std::min(m, std::abs(offset.y())), offset.y());
      corners_[side][c] = fs.position + fs.rotation * offset;
    }
    for (const Eigen::Vector3d& corner : corners_[side]) {
      const Eigen::Vector3d r = corner - s.com;
      for (const Eigen::Vector3d& e : edges_) {
        Phi_.col(n_beta_).head<3>() = e;
        Phi_.col(n_beta_).tail<3>() = r.cross(e);
        ++n_beta_;
      }
    }
  }
  for (auto& f : out->feet) f = FootWrench{};
  if (n_beta_ == 0) {  // no support: gravity only
    out->hdot_a << mg, Eigen::Vector3d::Zero();
    return true;
  }

  const double p = config_.contact.priority_weight;
  Vector6d w;
  w << Eigen::Vector3d::Constant(in.priority == Priority::kLinear ? p : 1.0),
      Eigen::Vector3d::Constant(in.priority == Priority::kLinear ? 1.0 : p);
  Vector6d target;
  target << in.ldot_d - mg, in.kdot_d;
  const int n = n_beta_;
  auto Phi = Phi_.leftCols(n);
  auto H = H1_.topLeftCorner(n, n);
  auto WPhi = WPhi_.leftCols(n);
  WPhi.noalias() = w.asDiagonal() * Phi;
  H.noalias() = WPhi.transpose() * WPhi;
  // ε is relative to the lower-priority rows (weight 1), so it never swamps them.
  H.diagonal().array() += config_.contact.regularization;
  const Vector6d w_target = w.cwiseProduct(target);
  g1_.head(n).noalias() = WPhi.transpose() * w_target;
  g1_.head(n) = -g1_.head(n);
  auto beta = beta_.head(n);
  // Warm start from the last tick's forces when the support is the same: the
  // problem is strictly convex, so only the iterations change, not the answer.
  const NnlsStatus status = nnls_.Solve(H, g1_.head(n), beta, n == last_n_beta_);
  last_n_beta_ = status.converged ? n : 0;
  if (!status.converged || !beta_.head(n).allFinite()) return false;

  out->hdot_a.noalias() = Phi * beta_.head(n);
  out->hdot_a.head<3>() += mg;
  for (int side = 0; side < 2; ++side) {
    if (beta_offset_[side] < 0) continue;
    FootWrench& fw = out->feet[side];
    const FootState& fs = s.feet[side];
    double fz_total = 0;
    Eigen::Vector3d cop = Eigen::Vector3d::Zero();
    for (int c = 0; c < 4; ++c) {
      Eigen::Vector3d f = Eigen::Vector3d::Zero();
      for (int e = 0; e < 4; ++e) f += beta_[beta_offset_[side] + 4 * c + e] * edges_[e];
      fw.force += f;
      fw.moment += (corners_[side][c] - fs.position).cross(f);
      cop += f.z() * corners_[side][c];
      fz_total += f.z();
    }
    fw.cop = fz_total > 1e-9 ? Eigen::Vector3d(cop / fz_total) : fs.position;
  }
  return true;
}

void MomentumController::DefaultPoseAcceleration(const mjData* d, double kp, double kd,
                                                 Eigen::VectorXd* qacc_d) const {
  const mjModel* m = robot_.m();
  for (int j = 0; j < m->njnt; ++j) {
    const int dof = m->jnt_dofadr[j], adr = m->jnt_qposadr[j];
    if (dof >= nv_) break;
    switch (m->jnt_type[j]) {
      case mjJNT_FREE:
        for (int i = 0; i < 6; ++i) (*qacc_d)[dof + i] = 0;
        break;
      case mjJNT_BALL: {
        double err[3];
        mju_subQuat(err, robot_.default_qpos.data() + adr, d->qpos + adr);
        for (int i = 0; i < 3; ++i) (*qacc_d)[dof + i] = kp * err[i] - kd * d->qvel[dof + i];
        break;
      }
      default:
        (*qacc_d)[dof] = kp * (robot_.default_qpos[adr] - d->qpos[adr]) - kd * d->qvel[dof];
    }
  }
}

// Stage 2: q̈ minimising the weighted momentum, upper-body, swing-foot and
// posture errors, with each support foot's acceleration held (J_c q̈ + J̇_c q̇
// = -K v_c), solved through the KKT system's Schur complement.
bool MomentumController::SolveJointAccelerations(const mjData* d, const RobotState& s,
                                                 const MomentumInputs& in, MomentumOutputs* out) {
  const TaskConfig& t = config_.tasks;
  // Momentum, as a soft objective beside the hard constraint below:
  // ‖A q̈ + Ȧq̇ - ḣ_a‖² keeps H well conditioned along the momentum rows.
  const Vector6d h_target = out->hdot_a - s.A_dot_qvel;
  H2_.noalias() = t.momentum_weight * s.A.transpose() * s.A;
  g2_.noalias() = -t.momentum_weight * (s.A.transpose() * h_target);

  // Posture (weak, every actuated dof) and upper body: PD to the default pose.
  DefaultPoseAcceleration(d, t.posture_kp, t.posture_kd, &pd_);
  for (int j = 6; j < nv_; ++j) {
    H2_(j, j) += t.posture_weight;
    g2_[j] -= t.posture_weight * pd_[j];
  }
  DefaultPoseAcceleration(d, t.upper_body_kp, t.upper_body_kd, &pd_);
  for (int j : robot_.upper_body_dofs) {
    H2_(j, j) += t.upper_body_weight;
    g2_[j] -= t.upper_body_weight * pd_[j];
  }

  // Swing leg twist: with the swing foot's pose a task, the leg's swivel
  // about the vertical is redundant; left to the weak posture it drifts until
  // the hip or ankle reaches its limit and the foot spins.
  if (in.has_swing && t.leg_twist_weight > 0) {
    DefaultPoseAcceleration(d, t.leg_twist_kp, t.leg_twist_kd, &pd_);
    for (int j : robot_.feet[Index(in.swing)].twist_dofs) {
      H2_(j, j) += t.leg_twist_weight;
      g2_[j] -= t.leg_twist_weight * pd_[j];
    }
  }

  // Pelvis upright (heading free): ‖R q̈_root,ω - a_d‖² with the root's
  // angular dofs in the pelvis frame, so the task is diagonal in them.
  if (t.pelvis_weight > 0) {
    const Eigen::Matrix3d& R = s.pelvis_rotation;
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    const Eigen::AngleAxisd err(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * R.transpose());
    const Eigen::Vector3d omega = R * s.qvel.segment<3>(3);
    const Eigen::Vector3d a_d =
        R.transpose() * (t.pelvis_kp * err.angle() * err.axis() - t.pelvis_kd * omega);
    for (int i = 0; i < 3; ++i) {
      H2_(3 + i, 3 + i) += t.pelvis_weight;
      g2_[3 + i] -= t.pelvis_weight * a_d[i];
    }
  }

  // Swing foot: a_s^d = K_p (T_d ⊖ T) + K_d (v_d - v).
  if (in.has_swing) {
    const FootState& f = s.foot(in.swing);
    const Eigen::AngleAxisd rot_err(in.swing_rotation_d * f.rotation.transpose());
    Vector6d a_s;
    a_s.head<3>() = in.swing_kp * (in.swing_position_d - f.position) +
                    in.swing_kd * (in.swing_velocity_d.head<3>() - f.velocity.head<3>());
    a_s.tail<3>() = t.swing_rot_kp * rot_err.angle() * rot_err.axis() +
                    t.swing_rot_kd * (in.swing_velocity_d.tail<3>() - f.velocity.tail<3>());
    // Bounded demand: a far target must not ask more than the legs can give.
    const double n = a_s.head<3>().norm();
    if (in.swing_max_acc > 0 && n > in.swing_max_acc) a_s.head<3>() *= in.swing_max_acc / n;
    out->swing_acc_d = a_s;
    a_s -= f.bias;
    H2_.noalias() += t.swing_foot_weight * f.jacobian.transpose() * f.jacobian;
    g2_.noalias() -= t.swing_foot_weight * (f.jacobian.transpose() * a_s);
  }
  H2_.diagonal().array() += t.regularization;

  // Hard constraints: the admissible momentum rate, A q̈ = ḣ_a - Ȧq̇, so the
  // torques of stage 3 agree with the contact forces of stage 1; and each
  // support foot held, J_c q̈ = -J̇_c q̇ - K v_c.
  Jc_.topRows<6>() = s.A;
  bc_.head<6>() = h_target;
  int nc = 6;
  for (int side = 0; side < 2; ++side) {
    if (!in.support[side]) continue;
    const FootState& f = s.feet[side];
    Jc_.middleRows<6>(nc) = f.jacobian;
    bc_.segment<6>(nc) = -f.bias - t.contact_kd * f.velocity;
    // A sole that has started to roll onto an edge is turned back flat.
    bc_.segment<3>(nc + 3) += t.contact_kp * f.rotation.col(2).cross(Eigen::Vector3d::UnitZ());
    nc += 6;
  }

  llt_.compute(H2_);
  if (llt_.info() != Eigen::Success) return false;
  qacc0_ = -g2_;
  llt_.solveInPlace(qacc0_);
  auto Jc = Jc_.topRows(nc);
  auto Y = Y_.leftCols(nc);
  Y = Jc.transpose();
  llt_.solveInPlace(Y);
  const int which = nc / 6 - 1;  // 0: momentum only, 1: one foot, 2: two feet
  Eigen::MatrixXd& S = S_[which];
  Eigen::LLT<Eigen::MatrixXd>& llt_s = llt_s_[which];
  S.noalias() = Jc * Y;
  llt_s.compute(S);
  if (llt_s.info() != Eigen::Success) return false;
  auto lambda = lambda_.head(nc);
  lambda.noalias() = Jc * qacc0_;
  lambda -= bc_.head(nc);
  llt_s.solveInPlace(lambda);
  out->qacc = qacc0_;
  out->qacc.noalias() -= Y * lambda;
  if (in.has_swing) {
    const FootState& f = s.foot(in.swing);
    out->swing_acc = f.jacobian * out->qacc + f.bias;
  }
  return out->qacc.allFinite();
}

// Stage 3: τ = M q̈ + C q̇ + g - passive - Σ J_footᵀ [f; n], motors clamped.
bool MomentumController::ComputeTorques(const mjData* d, const RobotState& s,
                                        MomentumOutputs* out) {
  const mjModel* m = robot_.m();
  tmp_nv_.head(nv_) = out->qacc;
  mj_mulM(m, d, Mqacc_.data(), tmp_nv_.data());
  for (int j = 0; j < nv_; ++j) out->tau[j] = Mqacc_[j] + d->qfrc_bias[j] - d->qfrc_passive[j];
  for (int side = 0; side < 2; ++side) {
    const FootWrench& fw = out->feet[side];
    const Matrix6Xd& J = s.feet[side].jacobian;
    out->tau.noalias() -= J.topRows<3>().transpose() * fw.force;
    out->tau.noalias() -= J.bottomRows<3>().transpose() * fw.moment;
  }
  if (!out->tau.allFinite()) return false;
  out->root_residual = out->tau.head<6>().norm();
  out->saturated = ToMotorCommands(out->tau, &out->ctrl);
  return true;
}

void MomentumController::FallbackCommand(const mjData* d, MomentumOutputs* out) const {
  const TaskConfig& t = config_.tasks;
  // Stiff PD on the default pose with gravity and Coriolis compensation.
  Eigen::VectorXd& tau = out->tau;
  DefaultPoseAcceleration(d, t.upper_body_kp, t.upper_body_kd, &tau);
  for (int j = 0; j < nv_; ++j) {
    const double bias = std::isfinite(d->qfrc_bias[j]) ? d->qfrc_bias[j] : 0.0;
    double v = 10.0 * tau[j] + bias;  // roughly the limbs' inertia
    tau[j] = std::isfinite(v) ? v : 0.0;
  }
  ToMotorCommands(tau, &out->ctrl);
}

int MomentumController::ToMotorCommands(const Eigen::VectorXd& tau, Eigen::VectorXd* ctrl) const {
  const mjModel* m = robot_.m();
  int saturated = 0;
  for (int a = 0; a < m->nu; ++a) {
    const double u = tau[robot_.actuator_dof[a]] / robot_.actuator_gear[a];
    (*ctrl)[a] = u;
    if (m->actuator_ctrllimited[a]) {
      (*ctrl)[a] = std::clamp(u, m->actuator_ctrlrange[2 * a], m->actuator_ctrlrange[2 * a + 1]);
      saturated += (*ctrl)[a] != u;
    }
  }
  return saturated;
}

}  // namespace mstep

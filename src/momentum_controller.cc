#include "mstep/momentum_controller.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace mstep {

namespace {

// The weight of a bound's row, in acceleration units: ≫ every task weight.
constexpr double kBoundWeight = 1e4;

// Dense kernels for stage 2 on column-major storage (leading dimension ld),
// plain loops whose inner loops run down a column (so they vectorise). At
// the sizes here (n ≈ 40) Eigen's blocked LLT, triangular solve and GEMM
// spend most of their time packing and dispatching.

// In-place Cholesky of the lower triangle of the n x n matrix a: a = L Lᵀ,
// L in the lower triangle (the strict upper triangle is not read). False if
// a pivot is not positive (or not finite): a is not positive definite.
bool CholeskyLower(double* a, int n, int ld) {
  for (int j = 0; j < n; ++j) {
    double* cj = a + static_cast<std::ptrdiff_t>(j) * ld;
    for (int k = 0; k < j; ++k) {
      const double* ck = a + static_cast<std::ptrdiff_t>(k) * ld;
      const double ljk = ck[j];
      for (int i = j; i < n; ++i) cj[i] -= ck[i] * ljk;
    }
    const double d = cj[j];
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double l = std::sqrt(d);
    cj[j] = l;
    const double inv = 1.0 / l;
    for (int i = j + 1; i < n; ++i) cj[i] *= inv;
  }
  return true;
}

// b <- L⁻¹ b for the m columns of b (n x m, leading dimension ldb).
void ForwardSolve(const double* l, int n, int ld, double* b, int m, int ldb) {
  for (int c = 0; c < m; ++c) {
    double* bc = b + static_cast<std::ptrdiff_t>(c) * ldb;
    for (int j = 0; j < n; ++j) {
      const double* lj = l + static_cast<std::ptrdiff_t>(j) * ld;
      const double x = bc[j] / lj[j];
      bc[j] = x;
      for (int i = j + 1; i < n; ++i) bc[i] -= lj[i] * x;
    }
  }
}

// b <- L⁻ᵀ b for one vector b (n).
void BackSolve(const double* l, int n, int ld, double* b) {
  for (int j = n - 1; j >= 0; --j) {
    const double* lj = l + static_cast<std::ptrdiff_t>(j) * ld;
    double s = b[j];
    for (int i = j + 1; i < n; ++i) s -= lj[i] * b[i];
    b[j] = s / lj[j];
  }
}

}  // namespace

ToeServo ToeServoGains(const RobotModel& robot, const FootModel& foot, std::size_t k,
                       const TaskConfig& tasks) {
  const mjModel* m = robot.m();
  const double g = mju_norm3(m->opt.gravity), dt = m->opt.timestep;
  const double inertia = foot.toe_inertia[k];
  ToeServo servo;
  // The stiffness that turns the toe toe_give under the robot's weight at
  // its lever (the sole beyond the joint): at most what its inertia keeps
  // stable at the time step (ω dt = 0.5), critically damped on that inertia
  // (2 ω dt = 1).
  servo.load_stiffness = robot.mass * g * foot.toe_lever[k] / tasks.toe_give;
  const double stable = 0.25 * inertia / (dt * dt);
  servo.stiffness = std::min(servo.load_stiffness, stable);
  servo.damping = 2.0 * std::sqrt(servo.stiffness * inertia);
  return servo;
}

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
      dH_(nv_),
      gH_(nv_),
      pd_(nv_),
      tmp_nv_(robot.m()->nv),
      P_(6, std::max(nv_ - 6, 0)),
      Jt_(6, std::max(nv_ - 6, 0)),
      // Constraint rows: 24 at most, and a torque and a joint bound per joint.
      Kt_(std::max(nv_ - 6, 0), 24 + 2 * std::max(nv_ - 6, 0)),
      S2_(24 + 2 * std::max(nv_ - 6, 0), 24 + 2 * std::max(nv_ - 6, 0)),
      sj_(std::max(nv_ - 6, 0)),
      gt_(std::max(nv_ - 6, 0)),
      e_(24 + 2 * std::max(nv_ - 6, 0)),
      lambda_(24 + 2 * std::max(nv_ - 6, 0)),
      u_(std::max(nv_ - 6, 0)),
      H2_(nv_, nv_),
      B_(nv_, 19),
      Mqacc_(robot.m()->nv) {
  swing_cols_.reserve(nv_);
  for (int side = 0; side < 2; ++side)
    for (std::size_t k = 0; k < robot.feet[side].toe_dofs.size(); ++k)
      toe_servo_[side].push_back(ToeServoGains(robot, robot.feet[side], k, config_.tasks));
  H2_.setZero();
  B_.setZero();
  S2_.setZero();
  const double mu = config_.contact.friction;

  const double norm = std::sqrt(1 + mu * mu);
  edges_ = {Eigen::Vector3d(mu, 0, 1) / norm, Eigen::Vector3d(-mu, 0, 1) / norm,
            Eigen::Vector3d(0, mu, 1) / norm, Eigen::Vector3d(0, -mu, 1) / norm};
  Mqacc_.setZero();
  tmp_nv_.setZero();

  // The bounds of stage 2. A motor's torque range is its control range times
  // its gear; a dof without a limited motor has none.
  const mjModel* m = robot.m();
  const double inf = std::numeric_limits<double>::infinity();
  tau_lo_.setConstant(nv_, -inf);
  tau_hi_.setConstant(nv_, inf);
  for (int a = 0; a < m->nu; ++a) {
    if (!m->actuator_ctrllimited[a]) continue;
    const int j = robot.actuator_dof[a];
    const double g = robot.actuator_gear[a];
    const double lo = g * m->actuator_ctrlrange[2 * a], hi = g * m->actuator_ctrlrange[2 * a + 1];
    tau_lo_[j] = std::min(lo, hi);
    tau_hi_[j] = std::max(lo, hi);
  }
  is_passive_dof_.assign(nv_, 0);
  for (int j = 6; j < nv_; ++j)
    if (robot.torque_limit[j] == 0) {
      passive_dofs_.push_back(j);
      is_passive_dof_[j] = 1;
      tau_lo_[j] = tau_hi_[j] = 0.0;
    }
  q_lo_.setConstant(nv_, -inf);
  q_hi_.setConstant(nv_, inf);
  dof_qpos_.assign(nv_, -1);
  for (int j = 6; j < nv_; ++j) {
    const int jnt = m->dof_jntid[j];
    if (!m->jnt_limited[jnt] ||
        (m->jnt_type[jnt] != mjJNT_HINGE && m->jnt_type[jnt] != mjJNT_SLIDE))
      continue;
    dof_qpos_[j] = m->jnt_qposadr[jnt];
    q_lo_[j] = m->jnt_range[2 * jnt];
    q_hi_[j] = m->jnt_range[2 * jnt + 1];
  }
  active_.reserve(2 * static_cast<std::size_t>(nv_));
  qacc_lo_.setConstant(nv_, -inf);
  qacc_hi_.setConstant(nv_, inf);
  tau_c_.setZero(nv_);
  tau_plan_.setZero(nv_);
  M_.setZero(m->nv, m->nv);
}

bool MomentumController::Compute(const mjData* d, const RobotState& state, const MomentumInputs& in,
                                 MomentumOutputs* out) {
  if (out->qacc.size() != nv_) {  // first use: size once
    out->qacc.setZero(nv_);
    out->tau.setZero(nv_);
    out->ctrl.setZero(robot_.m()->nu);
  }
  // A state or input with a non-finite number goes straight to the fallback.
  const bool finite = in.ldot_d.allFinite() && in.kdot_d.allFinite() && state.com.allFinite() &&
                      state.l.allFinite() && state.k.allFinite() && state.qvel.allFinite() &&
                      state.A.allFinite() && state.A_dot_qvel.allFinite();
  out->ok = finite && SolveContactForces(state, in, out) &&
            SolveJointAccelerations(d, state, in, out) && ComputeTorques(d, out);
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
  const int supports = in.support[0] + in.support[1];
  for (int side = 0; side < 2; ++side) {
    beta_offset_[side] = -1;
    if (!in.support[side]) continue;
    beta_offset_[side] = n_beta_;
    // The sole shrunk by the margin: a CoP planned on the very edge tips the
    // foot. And, if asked, to where the ankle holds the CoP under the sole's
    // share of the weight (at least a fifth of the sole each way). A plan
    // within the motors' torques (torque_limits) asks it too: the support
    // ankle's torque is set by the sole's wrench, the foot held still, so no
    // q̈ of stage 2 can bring it within its range if stage 1 plans beyond it.
    const FootState& fs = s.feet[side];
    const FootModel& fm = robot_.feet[side];
    const double m = config_.contact.sole_margin;
    const bool ankle_hold = config_.contact.ankle_cop_limit || config_.tasks.torque_limits;
    const double load = ankle_hold ? -mg.z() / supports : 0.0;
    const SoleRange ankle = PlannedSole(fm, m, load);
    for (int c = 0; c < 4; ++c) {
      // In the sole frame, whose axes FootState::rotation gives in the world.
      Eigen::Vector3d offset = fm.sole_rotation.transpose() * (fm.corners[c] - fm.sole_center);
      offset.x() -= std::copysign(std::min(m, std::abs(offset.x())), offset.x());
      offset.y() -= std::copysign(std::min(m, std::abs(offset.y())), offset.y());
      if (load > 0) {
        offset.x() = std::clamp(offset.x(), ankle.lo.x(), ankle.hi.x());
        offset.y() = std::clamp(offset.y(), ankle.lo.y(), ankle.hi.y());
      }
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
  // H = (WΦ)ᵀ WΦ: inner products of 6-vectors, formed once per pair.
  for (int j = 0; j < n; ++j) {
    const Vector6d cj = WPhi.col(j);
    for (int i = j; i < n; ++i) H(i, j) = H(j, i) = WPhi.col(i).dot(cj);
  }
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

void MomentumController::LastContactProblem(Eigen::MatrixXd* H, Eigen::VectorXd* g,
                                            Eigen::VectorXd* beta) const {
  *H = H1_.topLeftCorner(n_beta_, n_beta_);
  *g = g1_.head(n_beta_);
  *beta = beta_.head(n_beta_);
}

void MomentumController::LastJointProblem(const mjData* d, const RobotState& s,
                                          const MomentumInputs& in, const MomentumOutputs& out,
                                          JointProblem* p) const {
  const TaskConfig& t = config_.tasks;
  const int n = nv_;
  p->H = dH_.asDiagonal();
  p->g = gH_;
  if (!t.momentum_constraint) {  // the rate an objective, as SolveDense has it
    p->H.noalias() += t.momentum_weight * s.A.transpose() * s.A;
    p->g.noalias() -= t.momentum_weight * s.A.transpose() * h_target_;
  }
  if (in.has_swing) {
    const Matrix6Xd& J = s.foot(in.swing).jacobian;
    p->H.noalias() += t.swing_foot_weight * J.transpose() * J;
    p->g.noalias() -= t.swing_foot_weight * J.transpose() * a_s_;
  }
  Eigen::MatrixXd M(n, n);
  mj_fullM(robot_.m(), d, M.data());
  const int supports = static_cast<int>(in.support[0]) + static_cast<int>(in.support[1]);
  const int n_eq =
      (t.momentum_constraint ? 6 : 0) + 6 * supports + static_cast<int>(passive_dofs_.size());
  p->A_eq.setZero(n_eq, n);
  p->b_eq.setZero(n_eq);
  int row = 0;
  if (t.momentum_constraint) {
    p->A_eq.topRows<6>() = s.A;
    p->b_eq.head<6>() = h_target_;
    row = 6;
  }
  for (int side = 0; side < 2; ++side) {
    if (!in.support[side]) continue;
    p->A_eq.middleRows<6>(row) = s.feet[side].jacobian;
    p->b_eq.segment<6>(row) = bc_foot_[side];
    row += 6;
  }
  for (int j : passive_dofs_) {
    p->A_eq.row(row) = M.row(j);
    p->b_eq[row++] = -tau_c_[j];
  }
  // One row per bound that binds anything: a torque row of M, or a dof's own.
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> lo, hi;
  p->torque_row.clear();
  const bool joints = t.joint_limit_time > 0 || t.knee_limit_time > 0;
  for (int j = 6; j < n; ++j) {
    if (is_passive_dof_[j]) continue;
    if (t.torque_limits && (std::isfinite(tau_lo_[j]) || std::isfinite(tau_hi_[j]))) {
      rows.push_back(M.row(j));
      lo.push_back(tau_lo_[j] - tau_c_[j]);
      hi.push_back(tau_hi_[j] - tau_c_[j]);
      p->torque_row.push_back(1);
    }
    if (joints && dof_qpos_[j] >= 0 && (std::isfinite(qacc_lo_[j]) || std::isfinite(qacc_hi_[j]))) {
      rows.push_back(Eigen::RowVectorXd::Unit(n, j));
      lo.push_back(qacc_lo_[j]);
      hi.push_back(qacc_hi_[j]);
      p->torque_row.push_back(0);
    }
  }
  const int n_in = static_cast<int>(rows.size());
  p->C.resize(n_in, n);
  p->l.resize(n_in);
  p->u.resize(n_in);
  for (int i = 0; i < n_in; ++i) {
    p->C.row(i) = rows[i];
    p->l[i] = lo[i];
    p->u[i] = hi[i];
  }
  p->qacc = out.qacc;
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
// posture errors, with the admissible momentum rate and each support foot's
// acceleration held (J_c q̈ + J̇_c q̇ = -K v_c).
bool MomentumController::SolveJointAccelerations(const mjData* d, const RobotState& s,
                                                 const MomentumInputs& in, MomentumOutputs* out) {
  const TaskConfig& t = config_.tasks;
  GeneralisedForceOffset(d, s, *out);
  // The tasks on single dofs make a diagonal Hessian dH and a gradient gH.
  dH_.setZero();
  gH_.setZero();
  // Posture (weak, every actuated dof) and upper body: PD to the default pose.
  DefaultPoseAcceleration(d, t.posture_kp, t.posture_kd, &pd_);
  for (int j = 6; j < nv_; ++j) {
    dH_[j] += t.posture_weight;
    gH_[j] -= t.posture_weight * pd_[j];
  }
  DefaultPoseAcceleration(d, t.upper_body_kp, t.upper_body_kd, &pd_);
  for (int j : robot_.upper_body_dofs) {
    dH_[j] += t.upper_body_weight;
    gH_[j] -= t.upper_body_weight * pd_[j];
  }
  // Toes: the plan takes each sole as rigid; they hold the standing pose as
  // the upper body does (and stage 3's servo holds them under load).
  for (const FootModel& f : robot_.feet)
    for (int j : f.toe_dofs) {
      dH_[j] += t.upper_body_weight;
      gH_[j] -= t.upper_body_weight * pd_[j];
    }
  // A passive dof cannot be servoed: its acceleration is its dynamics'
  // (held at zero torque below), and a pose task on it would steer the
  // joints it hangs from instead.
  for (int j : passive_dofs_) {
    dH_[j] = 0.0;
    gH_[j] = 0.0;
  }

  // Swing leg twist: with the swing foot's pose a task, the leg's swivel
  // about the vertical is redundant; left to the weak posture it drifts until
  // the hip or ankle reaches its limit and the foot spins.
  if (in.has_swing && t.leg_twist_weight > 0) {
    DefaultPoseAcceleration(d, t.leg_twist_kp, t.leg_twist_kd, &pd_);
    for (int j : robot_.feet[Index(in.swing)].twist_dofs) {
      dH_[j] += t.leg_twist_weight;
      gH_[j] -= t.leg_twist_weight * pd_[j];
    }
  }

  // Pelvis upright (heading free): ‖R q̈_root,ω - a_d‖² with the root's
  // angular dofs in the pelvis frame, so the task is diagonal in them. The
  // pelvis's up axis vertical: its axes (forward, left, up) P, upright.
  if (t.pelvis_weight > 0) {
    const Eigen::Matrix3d& R = s.pelvis_rotation;
    const Eigen::Matrix3d P = robot_.PelvisFrame(R);
    const double yaw = std::atan2(P(1, 0), P(0, 0));
    const Eigen::AngleAxisd err(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * P.transpose());
    const Eigen::Vector3d omega = R * s.qvel.segment<3>(3);
    const Eigen::Vector3d a_d =
        R.transpose() * (t.pelvis_kp * err.angle() * err.axis() - t.pelvis_kd * omega);
    for (int i = 0; i < 3; ++i) {
      dH_[3 + i] += t.pelvis_weight;
      gH_[3 + i] -= t.pelvis_weight * a_d[i];
    }
  }
  dH_.array() += t.regularization;

  // Swing foot: a_s^d = a_d + K_p (T_d ⊖ T) + K_d (v_d - v); the task is
  // w_s ‖J_s q̈ + J̇_s q̇ - a_s^d‖².
  Vector6d a_s = Vector6d::Zero();
  if (in.has_swing) {
    const FootState& f = s.foot(in.swing);
    const Eigen::AngleAxisd rot_err(in.swing_rotation_d * f.rotation.transpose());
    a_s.head<3>() = in.swing_acceleration_d + in.swing_kp * (in.swing_position_d - f.position) +
                    in.swing_kd * (in.swing_velocity_d.head<3>() - f.velocity.head<3>());
    a_s.tail<3>() = t.swing_rot_kp * rot_err.angle() * rot_err.axis() +
                    t.swing_rot_kd * (in.swing_velocity_d.tail<3>() - f.velocity.tail<3>());
    // Bounded demand: a far target must not ask more than the legs can give.
    const double n = a_s.head<3>().norm();
    if (in.swing_max_acc > 0 && n > in.swing_max_acc) a_s.head<3>() *= in.swing_max_acc / n;
    out->swing_acc_d = a_s;
    a_s -= f.bias;
  }

  // Hard constraints: the admissible momentum rate, A q̈ = ḣ_a - Ȧq̇, so the
  // torques of stage 3 agree with the contact forces of stage 1 (unless
  // momentum_constraint is off: then the rate is an objective of weight
  // momentum_weight); and each support foot held, J_c q̈ = -J̇_c q̇ - K v_c.
  const Vector6d h_target = out->hdot_a - s.A_dot_qvel;
  for (int side = 0; side < 2; ++side) {
    if (!in.support[side]) continue;
    const FootState& f = s.feet[side];
    bc_foot_[side] = -f.bias - t.contact_kd * f.velocity;
  }

  // The reduced solve takes the momentum rate as a constraint, and needs the
  // joints' diagonal weights positive and of comparable size (its accuracy
  // goes with their spread); else the dense one.
  // A passive dof's weight is the regularisation alone: its zero-torque row
  // holds it, and it is left out of the spread.
  bool reduced = nv_ > 6 && t.momentum_constraint;
  if (reduced) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (int j = 6; j < nv_; ++j) {
      if (is_passive_dof_[j]) {
        reduced &= dH_[j] > 0;
        continue;
      }
      lo = std::min(lo, dH_[j]);
      hi = std::max(hi, dH_[j]);
    }
    reduced = reduced && lo > 0 && std::isfinite(hi) && hi <= 1e6 * lo;
  }
  h_target_ = h_target;
  a_s_ = a_s;
  const bool ok = reduced ? SolveReduced(d, s, in, h_target, a_s, out)
                          : SolveDense(d, s, in, h_target, a_s, out);
  if (!ok) return false;
  if (in.has_swing) {
    const FootState& f = s.foot(in.swing);
    out->swing_acc = f.jacobian * out->qacc + f.bias;
  }
  return out->qacc.allFinite();
}

// The QP of stage 2 is
//   min ½ q̈ᵀ H q̈ + gᵀ q̈   s.t.  A q̈ = h,  J_f q̈ = b_f (each support foot),
// H = w_m AᵀA + diag(dH) + w_s J_sᵀJ_s, g = -w_m Aᵀh + gH - w_s J_sᵀ a_s
// (with momentum_constraint off, A q̈ = h is dropped and the dense solve kept).
// On the feasible set the momentum term w_m ‖A q̈ - h‖² is zero, so it does
// not move the minimiser; the reduced solve leaves it out. A's root block
// A_r (the whole body's inertia seen from the root) is invertible, so the
// momentum constraint gives the root's accelerations from the joints':
// q̈_r = t - P q̈_j, t = A_r⁻¹ h, P = A_r⁻¹ A_j. What remains, in q̈_j only, is
// a diagonal D_j (the joints' dH, all positive) plus the root's and the swing
// foot's squared terms; each becomes an auxiliary variable with unit weight,
//   z_r = D_r^½ (t - P q̈_j),   z_s = √w_s (J̃_s q̈_j + J_s,r t - a_s),
// with J̃ = J_j - J_r P, so the Hessian is diagonal, and the KKT system is
// solved through its Schur complement (at most 24 x 24) in the constraints
//   D_r^½ P q̈_j + z_r = D_r^½ t,  -√w_s J̃_s q̈_j + z_s = √w_s (J_s,r t - a_s),
//   J̃_f q̈_j = b_f - J_f,r t.
// With K the rows of these constraints on q̈_j and Ks = K D_j^-½ (kept as
// the columns of Kt_), S = Ks Ksᵀ + I on the auxiliary rows, the multipliers
// solve S λ = -Ks g̃ - e, g̃ = D_j^-½ (g_j - Pᵀ g_r), and q̈_j = D_j^-½
// (-g̃ - Ksᵀ λ). Exactly the minimiser of the dense form, in fewer flops
// (no nv x nv factorisation), and better conditioned: the diagonal it
// inverts is the joints' task weights (≥ the posture weight; a passive dof's,
// the regularisation).
bool MomentumController::SolveReduced(const mjData* d, const RobotState& s,
                                      const MomentumInputs& in, const Vector6d& h_target,
                                      const Vector6d& a_s, MomentumOutputs* out) {
  const TaskConfig& t = config_.tasks;
  const int nj = nv_ - 6;
  lu_root_.compute(s.A.leftCols<6>());
  P_.noalias() = lu_root_.solve(s.A.rightCols(nj));
  root_t_ = lu_root_.solve(h_target);
  sj_ = dH_.tail(nj).cwiseSqrt().cwiseInverse();  // D_j^-½

  // J̃ = J_j - J_r P and J_r t for a 6-row Jacobian J.
  auto reduce = [&](const Matrix6Xd& J, Vector6d* c) {
    const Eigen::Matrix<double, 6, 6> Jr = J.leftCols<6>();
    Jt_ = J.rightCols(nj);
    Jt_.noalias() -= Jr.lazyProduct(P_);
    *c = Jr * root_t_;
  };
  int m = 0;
  for (int k = 0; k < 6; ++k) {  // the root's diagonal task, z_r
    const double w = std::sqrt(dH_[k]);
    Kt_.col(m) = (w * P_.row(k).transpose()).cwiseProduct(sj_);
    e_[m] = w * root_t_[k];
    ++m;
  }
  const int m_aux = in.has_swing ? 12 : 6;  // rows with an auxiliary variable
  if (in.has_swing) {
    Vector6d c;
    reduce(s.foot(in.swing).jacobian, &c);
    const double w = std::sqrt(t.swing_foot_weight);
    for (int k = 0; k < 6; ++k) {
      Kt_.col(m) = (-w * Jt_.row(k).transpose()).cwiseProduct(sj_);
      e_[m] = w * (c[k] - a_s[k]);
      ++m;
    }
  }
  for (int side = 0; side < 2; ++side) {
    if (!in.support[side]) continue;
    Vector6d c;
    reduce(s.feet[side].jacobian, &c);
    for (int k = 0; k < 6; ++k) {
      Kt_.col(m) = Jt_.row(k).transpose().cwiseProduct(sj_);
      e_[m] = bc_foot_[side][k] - c[k];
      ++m;
    }
  }
  // g̃ = D_j^-½ (g_j - Pᵀ g_r).
  gt_ = gH_.tail(nj);
  gt_.noalias() -= P_.transpose() * gH_.head<6>();
  gt_.array() *= sj_.array();
  // The passive dofs' rows (zero torque) from the start: they always hold.
  active_.clear();
  if (!passive_dofs_.empty()) {
    mj_fullM(robot_.m(), d, M_.data());
    for (int j : passive_dofs_) active_.push_back({j, true, true});
  }
  const int rows = BoundRows(m);
  return SolveReducedRows(rows, m_aux, m, out) && HoldBounds(d, s, m_aux, m, out);
}

double MomentumController::BoundOf(const ActiveBound& b) const {
  if (b.torque) return b.upper ? tau_hi_[b.dof] : tau_lo_[b.dof];
  return b.upper ? qacc_hi_[b.dof] : qacc_lo_[b.dof];
}

int MomentumController::BoundRows(int m_fixed) {
  const int nj = nv_ - 6;
  int row = m_fixed;
  for (const ActiveBound& b : active_) {
    const int i = b.dof;
    auto k = Kt_.col(row);
    if (b.torque) {
      // τ_i = G_i q̈_j + M_i,r t + c_i with G_i = M_i,j - M_i,r P.
      const auto Mi = M_.col(i);  // = row i: M is symmetric
      const double w = std::sqrt(kBoundWeight) / Mi[i];
      k.noalias() = -P_.transpose() * Mi.head<6>();
      k += Mi.segment(6, nj);
      k.array() *= w * sj_.array();
      e_[row] = w * (BoundOf(b) - Mi.head<6>().dot(root_t_) - tau_c_[i]);
    } else {
      const double w = std::sqrt(kBoundWeight);
      k.setZero();
      k[i - 6] = w * sj_[i - 6];
      e_[row] = w * BoundOf(b);
    }
    ++row;
  }
  return row;
}

bool MomentumController::SolveReducedRows(int m, int m_aux, int m_fixed, MomentumOutputs* out) {
  const int nj = nv_ - 6;
  auto lambda = lambda_.head(m);
  for (int b = 0; b < m; ++b) {
    const auto kb = Kt_.col(b);
    for (int a = b; a < m; ++a) S2_(a, b) = Kt_.col(a).dot(kb);
    if (b < m_aux || b >= m_fixed) S2_(b, b) += 1.0;
    lambda[b] = -kb.dot(gt_) - e_[b];
  }
  const int lds = static_cast<int>(S2_.rows());
  if (!CholeskyLower(S2_.data(), m, lds)) return false;
  ForwardSolve(S2_.data(), m, lds, lambda.data(), 1, m);
  BackSolve(S2_.data(), m, lds, lambda.data());
  u_ = -gt_;
  u_.noalias() -= Kt_.leftCols(m) * lambda;
  out->qacc.tail(nj) = u_.cwiseProduct(sj_);
  out->qacc.head<6>() = root_t_;
  out->qacc.head<6>().noalias() -= P_ * out->qacc.tail(nj);
  return true;
}

// The bounds of stage 2: for each dof j, τ_lo ≤ τ_j ≤ τ_hi with τ = M q̈ + c
// (stage 3), and q̈_lo ≤ q̈_j ≤ q̈_hi, the accelerations that, held for
// joint_limit_time h, stop the joint inside its range:
// q̈_hi = 2 (q_hi - q - q̇ h) / h². An active set: each bound the plan
// violates becomes a row, one more auxiliary variable of weight
// kBoundWeight on (bound - value) (in acceleration units: a torque row is
// divided by the dof's own inertia M_jj), and a bound the plan has moved
// inside is dropped, until neither happens. The penalty keeps the KKT
// system regular when the bounds and the hard constraints disagree (more
// bounds than joints, or a momentum rate the motors cannot make): the
// tasks then yield first and the bounds are held nearly, not exactly, and
// stage 3's clamp takes the rest. The weighted rows make the solve that of
// an inequality-constrained QP when the bounds can be met. A passive dof's
// torque, 0 ≤ τ_j ≤ 0, is such a row from the first solve on (SolveReduced),
// with or without torque_limits, and is never dropped.
bool MomentumController::HoldBounds(const mjData* d, const RobotState& s, int m_aux, int m_fixed,
                                    MomentumOutputs* out) {
  constexpr int kMaxBoundPasses = 10;
  const TaskConfig& t = config_.tasks;
  const mjModel* m = robot_.m();
  const bool joints = t.joint_limit_time > 0 || t.knee_limit_time > 0;
  const int passive = static_cast<int>(passive_dofs_.size());  // their rows are not counted
  out->bounds_active = 0;
  if (!t.torque_limits && !joints) return true;
  if (joints) {
    const double inf = std::numeric_limits<double>::infinity();
    for (int j = 6; j < nv_; ++j) {
      if (dof_qpos_[j] < 0) continue;
      const bool knee = j == robot_.knee_dofs[0] || j == robot_.knee_dofs[1];
      const double h = t.joint_limit_time > 0 ? t.joint_limit_time : knee ? t.knee_limit_time : 0.0;
      if (h <= 0) {
        qacc_lo_[j] = -inf;
        qacc_hi_[j] = inf;
        continue;
      }
      const double q = d->qpos[dof_qpos_[j]], drift = q + s.qvel[j] * h;
      qacc_lo_[j] = 2.0 * (q_lo_[j] - drift) / (h * h);
      qacc_hi_[j] = 2.0 * (q_hi_[j] - drift) / (h * h);
    }
  }
  auto value_of = [&](const ActiveBound& b) {
    return b.torque ? tau_plan_[b.dof] : out->qacc[b.dof];
  };
  auto is_active = [&](int dof, bool torque) {
    for (const ActiveBound& b : active_)
      if (b.dof == dof && b.torque == torque) return true;
    return false;
  };
  bool dense_M = !passive_dofs_.empty();  // formed for their rows
  for (int pass = 0; pass < kMaxBoundPasses; ++pass) {
    if (t.torque_limits) {  // the plan's torques, τ = M q̈ + c
      if (dense_M) {
        tau_plan_.noalias() = M_.topLeftCorner(nv_, nv_) * out->qacc;
        tau_plan_ += tau_c_;
      } else {
        GeneralisedForces(d, out->qacc, &tau_plan_);
      }
    }
    bool changed = false;
    const auto inside = [&](const ActiveBound& b) {
      if (b.torque && is_passive_dof_[b.dof]) return false;  // held from the first solve
      const bool in = b.upper ? value_of(b) < BoundOf(b) : value_of(b) > BoundOf(b);
      changed |= in;
      return in;
    };
    active_.erase(std::remove_if(active_.begin(), active_.end(), inside), active_.end());
    for (int j = 6; j < nv_; ++j) {
      auto add_if_violated = [&](bool torque, double v, double lo, double hi) {
        const double tol = 1e-6 * (1.0 + std::max(std::abs(lo), std::abs(hi)));
        const bool room = m_fixed + static_cast<int>(active_.size()) < Kt_.cols();
        if ((v > hi + tol || v < lo - tol) && !is_active(j, torque) && room) {
          active_.push_back({j, torque, v > hi});
          changed = true;
        }
      };
      if (t.torque_limits) add_if_violated(true, tau_plan_[j], tau_lo_[j], tau_hi_[j]);
      // A passive joint meets its range as MuJoCo's limit stops it: a bound
      // on its acceleration, like a pose task, would steer its parents.
      if (joints && dof_qpos_[j] >= 0 && !is_passive_dof_[j])
        add_if_violated(false, out->qacc[j], qacc_lo_[j], qacc_hi_[j]);
    }
    if (!changed) break;
    if (!dense_M) {
      mj_fullM(m, d, M_.data());
      dense_M = true;
    }
    if (!SolveReducedRows(BoundRows(m_fixed), m_aux, m_fixed, out)) return false;
  }
  out->bounds_active = static_cast<int>(active_.size()) - passive;
  return true;
}

// The same QP with the dense H: H = L Lᵀ, W = L⁻¹ J_cᵀ and w = -L⁻¹ g, then
// (Wᵀ W) λ = Wᵀ w - b_c and q̈ = L⁻ᵀ (w - W λ). For weights the reduced solve
// does not take (a joint without any weight).
bool MomentumController::SolveDense(const mjData* d, const RobotState& s, const MomentumInputs& in,
                                    const Vector6d& h_target, const Vector6d& a_s,
                                    MomentumOutputs* out) {
  const TaskConfig& t = config_.tasks;
  const int n = nv_;
  const int ldh = static_cast<int>(H2_.rows()), ldb = static_cast<int>(B_.rows());
  // The first six columns of B are Aᵀ, the momentum rows of J_cᵀ.
  for (int k = 0; k < 6; ++k) B_.col(k) = s.A.row(k).transpose();
  const double wm = t.momentum_weight;
  for (int j = 0; j < n; ++j) {  // lower triangle of w_m AᵀA + diag(dH)
    double* hj = H2_.col(j).data();
    for (int i = j; i < n; ++i) hj[i] = 0.0;
    for (int k = 0; k < 6; ++k) {
      const double* ak = B_.col(k).data();
      const double c = wm * ak[j];
      for (int i = j; i < n; ++i) hj[i] += c * ak[i];
    }
    hj[j] += dH_[j];
  }
  auto g2 = tmp_nv_.head(n);  // g (stage 3 reuses the scratch)
  g2 = gH_;
  g2.noalias() -= B_.leftCols<6>() * (wm * h_target);
  if (in.has_swing) {
    // w Jᵀ J on the foot's chain only: the Jacobian's other columns are zero.
    const Matrix6Xd& J = s.foot(in.swing).jacobian;
    swing_cols_.clear();
    for (int j = 0; j < n; ++j)
      if (!(J.col(j).array() == 0.0).all()) swing_cols_.push_back(j);
    const double ws = t.swing_foot_weight;
    const int nz = static_cast<int>(swing_cols_.size());
    for (int b = 0; b < nz; ++b) {
      const int j = swing_cols_[b];
      for (int a = b; a < nz; ++a) {
        const int i = swing_cols_[a];
        H2_(i, j) += ws * J.col(i).dot(J.col(j));
      }
    }
    g2.noalias() -= J.transpose() * (ws * a_s);
  }
  // Passive dofs: w_p (M_p q̈ + c_p)², their torque held near zero with a
  // bound's weight (in acceleration units: the row divided by M_pp).
  if (!passive_dofs_.empty()) {
    mj_fullM(robot_.m(), d, M_.data());
    for (int p : passive_dofs_) {
      const auto Mp = M_.col(p).head(n);  // = row p: M is symmetric
      const double w = kBoundWeight / (Mp[p] * Mp[p]);
      for (int j = 0; j < n; ++j) {
        const double c = w * Mp[j];
        for (int i = j; i < n; ++i) H2_(i, j) += c * Mp[i];
      }
      g2.noalias() += (w * tau_c_[p]) * Mp;
    }
  }
  // The constraints' columns: the momentum rows (unless the rate is only an
  // objective), then each support foot's.
  int nc = 0;
  if (t.momentum_constraint) {
    e_.head<6>() = h_target;
    nc = 6;
  }
  for (int side = 0; side < 2; ++side) {
    if (!in.support[side]) continue;
    B_.middleCols<6>(nc) = s.feet[side].jacobian.transpose();
    e_.segment<6>(nc) = bc_foot_[side];
    nc += 6;
  }
  B_.col(nc) = -g2;

  if (!CholeskyLower(H2_.data(), n, ldh)) return false;
  ForwardSolve(H2_.data(), n, ldh, B_.data(), nc + 1, ldb);
  const auto w = B_.col(nc);
  auto lambda = lambda_.head(nc);
  for (int b = 0; b < nc; ++b) {
    const auto wb = B_.col(b);
    for (int a = b; a < nc; ++a) S2_(a, b) = B_.col(a).dot(wb);
    lambda[b] = wb.dot(w) - e_[b];
  }
  const int lds = static_cast<int>(S2_.rows());
  if (nc > 0) {
    if (!CholeskyLower(S2_.data(), nc, lds)) return false;
    ForwardSolve(S2_.data(), nc, lds, lambda.data(), 1, nc);
    BackSolve(S2_.data(), nc, lds, lambda.data());
  }
  out->qacc = w;
  out->qacc.noalias() -= B_.leftCols(nc) * lambda;
  BackSolve(H2_.data(), n, ldh, out->qacc.data());
  return true;
}

void MomentumController::GeneralisedForceOffset(const mjData* d, const RobotState& s,
                                                const MomentumOutputs& out) {
  for (int j = 0; j < nv_; ++j) tau_c_[j] = d->qfrc_bias[j] - d->qfrc_passive[j];
  for (int side = 0; side < 2; ++side) {
    const FootWrench& fw = out.feet[side];
    const Matrix6Xd& J = s.feet[side].jacobian;
    tau_c_.noalias() -= J.topRows<3>().transpose() * fw.force;
    tau_c_.noalias() -= J.bottomRows<3>().transpose() * fw.moment;
  }
}

void MomentumController::GeneralisedForces(const mjData* d, const Eigen::VectorXd& qacc,
                                           Eigen::VectorXd* tau) {
  tmp_nv_.head(nv_) = qacc;
  mj_mulM(robot_.m(), d, Mqacc_.data(), tmp_nv_.data());
  *tau = Mqacc_.head(nv_) + tau_c_;
}

// Stage 3: τ = M q̈ + c, c = C q̇ + g - passive - Σ J_footᵀ [f; n], plus the
// joints' friction if asked, motors clamped.
bool MomentumController::ComputeTorques(const mjData* d, MomentumOutputs* out) {
  GeneralisedForces(d, out->qacc, &out->tau);
  // Toes: the plan carries the ground's force on the whole sole through
  // the foot body, so nothing above holds a toe against the part of it that
  // bears on the toe. A stiff servo does, as a rigid sole's (ToeServo).
  for (int side = 0; side < 2; ++side)
    for (std::size_t k = 0; k < toe_servo_[side].size(); ++k) {
      const int j = robot_.feet[side].toe_dofs[k];
      if (is_passive_dof_[j]) continue;  // no motor to servo it
      const int adr = robot_.m()->jnt_qposadr[robot_.m()->dof_jntid[j]];
      const ToeServo& servo = toe_servo_[side][k];
      out->tau[j] +=
          servo.stiffness * (robot_.default_qpos[adr] - d->qpos[adr]) - servo.damping * d->qvel[j];
    }
  // MuJoCo's joint friction is a constraint force, not in qfrc_passive: a
  // joint asked to move meets up to its frictionloss, which the plan left out.
  const double v_f = config_.tasks.friction_velocity;
  if (v_f > 0) {
    const mjModel* m = robot_.m();
    for (int j = 6; j < nv_; ++j) {
      const double f = is_passive_dof_[j] ? 0.0 : m->dof_frictionloss[j];
      if (f > 0) out->tau[j] += f * std::tanh((d->qvel[j] + m->opt.timestep * out->qacc[j]) / v_f);
    }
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

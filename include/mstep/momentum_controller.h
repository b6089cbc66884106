// The momentum controller of Lee & Goswami (the paper's Sec. II, Fig. 2):
// desired momentum rate -> admissible contact forces (stage 1) -> joint
// accelerations (stage 2) -> joint torques (stage 3).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <vector>

#include "mstep/config.h"
#include "mstep/nnls.h"
#include "mstep/robot.h"

namespace mstep {

// What the balance and stepping controllers hand to the momentum controller.
struct MomentumInputs {
  Eigen::Vector3d ldot_d = Eigen::Vector3d::Zero();  // l̇_d
  Eigen::Vector3d kdot_d = Eigen::Vector3d::Zero();  // k̇_d
  Priority priority = Priority::kLinear;
  std::array<bool, 2> support{true, true};  // feet held on the ground
  // Swing foot: T_d = (swing_position_d, swing_rotation_d), v_d.
  bool has_swing = false;
  Side swing = Side::kRight;
  Eigen::Vector3d swing_position_d = Eigen::Vector3d::Zero();
  Eigen::Matrix3d swing_rotation_d = Eigen::Matrix3d::Identity();
  Vector6d swing_velocity_d = Vector6d::Zero();
  // The swing foot's feedforward acceleration (the paper's 0; a timed swing's
  // path has its own).
  Eigen::Vector3d swing_acceleration_d = Eigen::Vector3d::Zero();
  // The swing foot's position gains and acceleration bound (0: unbounded);
  // the stepping controller fills them from the swing task's or a crossover's.
  double swing_kp = 0.0, swing_kd = 0.0, swing_max_acc = 0.0;
};

// Per-foot result of stage 1.
struct FootWrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // GRF (N)
  Eigen::Vector3d cop = Eigen::Vector3d::Zero();     // CoP on the sole (m)
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // about the sole centre
};

struct MomentumOutputs {
  Vector6d hdot_a = Vector6d::Zero();  // admissible [l̇; k̇] (stage 1)
  std::array<FootWrench, 2> feet;
  Eigen::VectorXd qacc;                     // q̈ (stage 2), nv
  Eigen::VectorXd tau;                      // generalised forces (stage 3), nv
  Eigen::VectorXd ctrl;                     // motor commands, nu, clamped
  double root_residual = 0.0;               // ‖τ[0:6]‖: how well stages 1 and 2 agree (N)
  int saturated = 0;                        // motors clamped at their limits this tick
  int bounds_active = 0;  // stage 2's torque and joint bounds it held (not the passive dofs' rows)
  Vector6d swing_acc_d = Vector6d::Zero();  // swing foot: desired acceleration
  Vector6d swing_acc = Vector6d::Zero();    // swing foot: planned acceleration
  bool ok = false;                          // false: a stage failed and ctrl holds the fallback
};

// The servo stage 3 holds a toe (a dof a foot body carries) with: τ = K (q₀
// - q) - D q̇ on top of the inverse dynamics. K turns it TaskConfig::toe_give
// under the robot's weight at the toe's lever (FootModel::toe_lever; that
// stiffness is load_stiffness), but is at most what the toe's inertia keeps
// stable at the time step; D damps that inertia critically.
struct ToeServo {
  double stiffness = 0.0;       // N m/rad
  double damping = 0.0;         // N m s/rad
  double load_stiffness = 0.0;  // N m/rad: the stiffness the weight asks
};
ToeServo ToeServoGains(const RobotModel& robot, const FootModel& foot, std::size_t k,
                       const TaskConfig& tasks);

// Stage 2's problem as a QP whose bounds are exact:
//   min ½ q̈ᵀ H q̈ + gᵀ q̈  s.t.  A_eq q̈ = b_eq,  l ≤ C q̈ ≤ u,
// the equalities the momentum rate (with momentum_constraint), each support
// foot held and each passive dof's zero torque; the inequalities the motors'
// torques (with torque_limits, τ = M q̈ + c) and the joints' stopping
// accelerations (with joint_limit_time or knee_limit_time). `qacc` is what
// the controller planned, its bounds held by a penalty (HoldBounds).
struct JointProblem {
  Eigen::MatrixXd H, A_eq, C;
  Eigen::VectorXd g, b_eq, l, u, qacc;
  std::vector<char> torque_row;  // per row of C: a torque (N m), else an acceleration
};

// Workspace and the three stages. Holds no state between ticks: every member
// but the configuration is scratch, sized at construction.
class MomentumController {
 public:
  // `config` as it runs: Controller passes its own, with the times scaled to
  // the robot (ScaleTimes); used on its own, scale it first.
  MomentumController(const RobotModel& robot, const ControllerConfig& config);

  // Runs the three stages; on failure fills ctrl with a joint-space PD hold
  // of the default pose and returns false. Never allocates, never emits NaN.
  bool Compute(const mjData* d, const RobotState& state, const MomentumInputs& in,
               MomentumOutputs* out);

  // Desired upper-body and posture accelerations: PD to the default pose.
  void DefaultPoseAcceleration(const mjData* d, double kp, double kd,
                               Eigen::VectorXd* qacc_d) const;

  // The fallback command: PD hold of the default pose, clamped.
  void FallbackCommand(const mjData* d, MomentumOutputs* out) const;

  const ControllerConfig& config() const { return config_; }

  // Stage 1's problem in the last Compute, min ½ βᵀHβ + gᵀβ over β ≥ 0, and
  // the β it found (all empty without a support foot): to measure its solver
  // against others (bench/bench_stage1.cc). Copies; not for the control tick.
  void LastContactProblem(Eigen::MatrixXd* H, Eigen::VectorXd* g, Eigen::VectorXd* beta) const;

  // Stage 2's problem in the last Compute on (d, state, in), which gave
  // `out`: to measure its solve against a QP solver's
  // (bench/bench_stage2.cc). Allocates; not for the control tick.
  void LastJointProblem(const mjData* d, const RobotState& state, const MomentumInputs& in,
                        const MomentumOutputs& out, JointProblem* p) const;

 private:
  bool SolveContactForces(const RobotState& s, const MomentumInputs& in,
                          MomentumOutputs* out);  // stage 1
  bool SolveJointAccelerations(const mjData* d, const RobotState& s, const MomentumInputs& in,
                               MomentumOutputs* out);  // stage 2
  bool ComputeTorques(const mjData* d, MomentumOutputs* out);  // stage 3

  // Motor commands from generalised forces, clamped; returns how many clamped.
  int ToMotorCommands(const Eigen::VectorXd& tau, Eigen::VectorXd* ctrl) const;

  const RobotModel& robot_;
  ControllerConfig config_;
  int nv_ = 0;

  // Stage 1 scratch.
  Eigen::Matrix<double, 6, Eigen::Dynamic> Phi_;   // wrench per unit β
  Eigen::Matrix<double, 6, Eigen::Dynamic> WPhi_;  // priority-weighted Φ
  Eigen::MatrixXd H1_;
  Eigen::VectorXd g1_, beta_;
  std::array<Eigen::Vector3d, 4> edges_;                   // friction pyramid edges (world)
  std::array<std::array<Eigen::Vector3d, 4>, 2> corners_;  // sole corners used (world)
  NnlsSolver nnls_;
  int n_beta_ = 0;
  int last_n_beta_ = 0;  // size of the last solved stage 1 (its β warm-starts the next)
  std::array<int, 2> beta_offset_{-1, -1};

  // Stage 2, the two ways of solving its KKT system (see the .cc file).
  bool SolveReduced(const mjData* d, const RobotState& s, const MomentumInputs& in,
                    const Vector6d& h_target, const Vector6d& a_s, MomentumOutputs* out);
  bool SolveDense(const mjData* d, const RobotState& s, const MomentumInputs& in,
                  const Vector6d& h_target, const Vector6d& a_s, MomentumOutputs* out);
  // The reduced KKT system with m constraint rows, of which the first m_aux
  // and those from m_fixed on carry an auxiliary variable; fills out->qacc.
  bool SolveReducedRows(int m, int m_aux, int m_fixed, MomentumOutputs* out);
  // The bounds of stage 2, held by an active set around SolveReducedRows.
  bool HoldBounds(const mjData* d, const RobotState& s, int m_aux, int m_fixed,
                  MomentumOutputs* out);
  // c in τ = M q̈ + c: bias, passive and the contact wrenches of stage 1.
  void GeneralisedForceOffset(const mjData* d, const RobotState& s, const MomentumOutputs& out);
  // τ = M q̈ + c with MuJoCo's sparse M (c from GeneralisedForceOffset).
  void GeneralisedForces(const mjData* d, const Eigen::VectorXd& qacc, Eigen::VectorXd* tau);

  // Stage 2 scratch: the objective is ½ q̈ᵀ diag(dH) q̈ + gHᵀ q̈ plus the
  // momentum and swing-foot terms.
  Eigen::VectorXd dH_, gH_, pd_, tmp_nv_;
  Vector6d bc_foot_[2];
  Vector6d h_target_ = Vector6d::Zero(), a_s_ = Vector6d::Zero();  // the last tick's
  // Reduced path: the root eliminated through the momentum constraint.
  Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu_root_;
  Matrix6Xd P_, Jt_;         // A_root⁻¹ A_joints; a Jacobian on the joints
  Eigen::MatrixXd Kt_, S2_;  // scaled constraint rows (as columns), Schur complement
  Eigen::VectorXd sj_, gt_, e_, lambda_, u_;
  Vector6d root_t_;  // A_root⁻¹ (ḣ_a - Ȧq̇)
  // Bounds: per dof, the torque range (±inf where there is none) and the
  // joint range's qpos address (-1: not limited).
  Eigen::VectorXd tau_lo_, tau_hi_, q_lo_, q_hi_;
  std::vector<int> dof_qpos_;
  struct ActiveBound {
    int dof;
    bool torque;  // else the joint's acceleration
    bool upper;
  };
  std::vector<ActiveBound> active_;  // the bounds held, one row each
  double BoundOf(const ActiveBound& b) const;
  // Kt_'s and e_'s rows of the bounds in active_ from row m_fixed on (M_
  // formed); returns the rows in all.
  int BoundRows(int m_fixed);
  // Dofs no motor drives (a passive joint of the upper body): their torque
  // is held at zero, so the plan moves them as their dynamics do.
  std::vector<int> passive_dofs_;
  std::vector<char> is_passive_dof_;
  Eigen::VectorXd qacc_lo_, qacc_hi_, tau_c_, tau_plan_;
  Eigen::MatrixXd M_;  // the dense mass matrix, formed only when a bound binds
  // Dense path: H2_ holds H's lower triangle, then its Cholesky factor L;
  // B_ holds [J_cᵀ | -g], then L⁻¹ [J_cᵀ | -g].
  Eigen::MatrixXd H2_, B_;
  std::vector<int> swing_cols_;  // columns of the swing foot's Jacobian that are not zero

  // Stage 3: each foot's toe servos (one per toe dof), and scratch.
  std::array<std::vector<ToeServo>, 2> toe_servo_;
  Eigen::VectorXd Mqacc_;
};

}  // namespace mstep

// The robot: an immutable model (MJCF plus the description that says which
// bodies are the pelvis, trunk and feet), and the per-tick robot state the
// controllers read (centroidal momentum, its matrix, the feet's Jacobians).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace mstep {

// Deleters of MuJoCo's objects; owned = false for a model or data that
// belongs to someone else (a user's mujoco.MjModel, say), which is not freed.
struct MjModelDeleter {
  bool owned = true;
  void operator()(mjModel* m) const {
    if (owned) mj_deleteModel(m);
  }
};
struct MjDataDeleter {
  bool owned = true;
  void operator()(mjData* d) const {
    if (owned) mj_deleteData(d);
  }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

enum class Side { kLeft = 0, kRight = 1 };
inline int Index(Side s) { return static_cast<int>(s); }
inline Side Other(Side s) { return s == Side::kLeft ? Side::kRight : Side::kLeft; }
inline const char* SideName(Side s) { return s == Side::kLeft ? "left" : "right"; }

struct FootModel {
  std::string body_name;
  int body = -1;
  Eigen::Vector3d sole_center = Eigen::Vector3d::Zero();  // in the foot frame
  double length = 0.0;                                    // sole rectangle along the foot's x (m)
  double width = 0.0;                                     // along its y (m)
  // Corners of the sole in the foot frame: (+x+y, +x-y, -x-y, -x+y).
  std::array<Eigen::Vector3d, 4> corners;
  // The leg's dofs that turn about the vertical in the standing pose (the
  // twist of hip and ankle): with the foot held, the leg's swivel.
  std::vector<int> twist_dofs;
  // Radius of the leg segment the foot hangs from (the largest capsule,
  // cylinder or sphere of the foot's parent body; half the sole width if it
  // has none): what a swing foot passing in front of this one must clear.
  double shank_radius = 0.0;
};

// Everything about the robot that does not change while it runs.
struct RobotModel {
  MjModelPtr model;
  std::string description_path;
  std::string mjcf_path;
  int pelvis = -1;
  int trunk = -1;
  int nv_robot = 0;  // the robot's dofs, first in the model (boxes come after)
  std::array<FootModel, 2> feet;
  double mass = 0.0;
  Eigen::VectorXd default_qpos;       // nq, the standing pose
  std::vector<int> upper_body_dofs;   // dof indices of the upper body joints
  std::vector<int> actuator_dof;      // nu: the dof each motor drives
  std::vector<double> actuator_gear;  // nu
  Eigen::VectorXd torque_limit;       // nv; 0 for the free root
  double standing_com_height = 0.0;   // CoM height in the default pose
  double standing_pelvis_height = 0.0;
  double standing_hip_height = 0.0;  // hip joints above the soles, standing
  double leg_length = 0.0;           // hip joint to sole centre, leg straight
  Eigen::Vector2d default_stance = Eigen::Vector2d::Zero();  // left sole minus right, standing

  const mjModel* m() const { return model.get(); }
  int nv() const { return nv_robot; }
  const FootModel& foot(Side s) const { return feet[Index(s)]; }
};

// Loads a robot description YAML and the MJCF it names. extra_worldbody is
// MJCF inserted into <worldbody> (for thrown boxes), its names prefixed with
// kExtraPrefix. Throws Error.
inline constexpr const char* kExtraPrefix = "scenario_";
RobotModel LoadRobot(const std::string& description_path, const std::string& extra_worldbody = "");

// The description applied to a model loaded elsewhere (the same MJCF, loaded
// by the caller), which the RobotModel refers to but does not own: it must
// outlive the RobotModel. Throws Error.
RobotModel DescribeRobot(const std::string& description_path, const mjModel* m);

// Per-foot kinematics at the sole centre.
struct FootState {
  Eigen::Vector3d position;                // sole centre, world
  Eigen::Matrix3d rotation;                // foot frame in world
  Vector6d velocity;                       // [linear at sole centre; angular], world
  Matrix6Xd jacobian;                      // 6 x nv, rows as velocity
  Vector6d bias;                           // J̇q̇: the foot's acceleration at q̈ = 0
  std::array<Eigen::Vector3d, 4> corners;  // sole corners, world
  bool contact = false;                    // sole touches the ground
  double normal_force = 0.0;               // MuJoCo's contact normal force (N)
};

// What the controllers read each tick, computed once from mjData.
struct RobotState {
  double time = 0.0;
  Eigen::Vector3d com;      // r_G
  Eigen::Vector3d com_vel;  // ṙ_G
  Eigen::Vector3d l;        // linear momentum
  Eigen::Vector3d k;        // angular momentum about r_G
  Matrix6Xd A;              // centroidal momentum matrix, h = [l; k] = A q̇
  Vector6d A_dot_qvel;      // Ȧq̇
  std::array<FootState, 2> feet;
  Eigen::Matrix3d pelvis_rotation;
  Eigen::Vector3d pelvis_position;
  Eigen::VectorXd qvel;  // nv
  // The default pose minus q, per dof (a ball joint's as a rotation vector;
  // 0 for the free joint): how far each joint is from standing.
  Eigen::VectorXd pose_error;  // nv

  explicit RobotState(int nv = 0);
  const FootState& foot(Side s) const { return feet[Index(s)]; }
};

// Scratch for ComputeRobotState, sized once.
struct RobotStateWorkspace {
  explicit RobotStateWorkspace(const RobotModel& robot);
  RowMatrixXd M;                             // 6 x nv: the free joint's rows of M
  RowMatrixXd jacp, jacr;                    // 3 x nv
  std::vector<std::vector<int>> foot_chain;  // dofs from each foot to the root
};

// Fills state from d, which must hold mj_step1's (or mj_forward's) results.
void ComputeRobotState(const RobotModel& robot, const mjData* d, RobotStateWorkspace* ws,
                       RobotState* state);

// Centroidal momentum matrix A (rows [l; k]) and Ȧq̇ from M's free-joint rows
// and qfrc_bias (the root's Newton-Euler equation), as used by ComputeRobotState.
void ComputeCentroidalMomentumMatrix(const mjModel* m, const mjData* d, double mass,
                                     const Eigen::Ref<const RowMatrixXd>& M, Matrix6Xd* A,
                                     Vector6d* A_dot_qvel);

}  // namespace mstep

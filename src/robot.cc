#include "mstep/robot.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "mstep/config.h"
#include "yaml_archive.h"

namespace mstep {
namespace fs = std::filesystem;

namespace {

struct FootDescription {
  std::string body;
  Eigen::Vector3d sole_center = Eigen::Vector3d::Zero();
  Eigen::Vector2d sole_size = Eigen::Vector2d::Zero();
};

struct FeetDescription {
  FootDescription left, right;
};

struct RobotDescription {
  std::string mjcf;
  std::string default_pose_key;
  std::string pelvis;
  std::string trunk;
  FeetDescription feet;
  std::vector<std::string> upper_body_joints;
};

template <class A>
void Serialize(A* a, FootDescription* f) {
  a->Visit("body", &f->body);
  a->Visit("sole_center", &f->sole_center);
  a->Visit("sole_size", &f->sole_size, Bound::kPositive);
}
template <class A>
void Serialize(A* a, FeetDescription* f) {
  a->Visit("left", &f->left);
  a->Visit("right", &f->right);
}
template <class A>
void Serialize(A* a, RobotDescription* r) {
  a->Visit("mjcf", &r->mjcf);
  a->Visit("default_pose_key", &r->default_pose_key);
  a->Visit("pelvis", &r->pelvis);
  a->Visit("trunk", &r->trunk);
  a->Visit("feet", &r->feet);
  a->Visit("upper_body_joints", &r->upper_body_joints);
}

struct MjSpecDeleter {
  void operator()(mjSpec* s) const { mj_deleteSpec(s); }
};
using MjSpecPtr = std::unique_ptr<mjSpec, MjSpecDeleter>;

// MuJoCo's messages can span lines; ours are one line.
std::string OneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

// Loads MJCF from a file; with extra bodies, parses it as a spec (mjSpec),
// attaches the bodies of `extra` (MJCF of a <worldbody>'s children) to its
// world, drops the keyframes (they hold the robot's qpos only) and compiles.
MjModelPtr LoadMjcf(const std::string& path, const std::string& extra) {
  char error[1000] = "";
  if (extra.empty()) {
    MjModelPtr m(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)));
    if (!m) throw Error(path + ": MuJoCo cannot load the model: " + OneLine(error));
    return m;
  }
  MjSpecPtr spec(mj_parseXML(path.c_str(), nullptr, error, sizeof(error)));
  if (!spec) throw Error(path + ": MuJoCo cannot load the model: " + OneLine(error));
  const std::string child_xml = "<mujoco><worldbody>" + extra + "</worldbody></mujoco>";
  MjSpecPtr child(mj_parseXMLString(child_xml.c_str(), nullptr, error, sizeof(error)));
  if (!child) throw Error(path + ": cannot compose the extra bodies: " + OneLine(error));
  std::vector<mjsElement*> keys;
  for (mjsElement* k = mjs_firstElement(spec.get(), mjOBJ_KEY); k;
       k = mjs_nextElement(spec.get(), k))
    keys.push_back(k);
  for (mjsElement* k : keys) mjs_delete(spec.get(), k);
  mjsFrame* frame = mjs_addFrame(mjs_findBody(spec.get(), "world"), nullptr);
  mjsBody* child_world = mjs_findBody(child.get(), "world");
  std::vector<mjsElement*> bodies;
  for (mjsElement* b = mjs_firstElement(child.get(), mjOBJ_BODY); b;
       b = mjs_nextElement(child.get(), b))
    if (b != child_world->element && mjs_getParent(b) == child_world) bodies.push_back(b);
  for (mjsElement* b : bodies) {
    if (!mjs_attach(frame->element, b, kExtraPrefix, ""))
      throw Error(path + ": cannot compose the extra bodies: " + OneLine(mjs_getError(spec.get())));
  }
  MjModelPtr m(mj_compile(spec.get(), nullptr));
  if (!m)
    throw Error(path + ": MuJoCo cannot load the composed model: " +
                OneLine(mjs_getError(spec.get())));
  return m;
}

int BodyId(const mjModel* m, const std::string& name, const std::string& file,
           const std::string& key) {
  const int id = mj_name2id(m, mjOBJ_BODY, name.c_str());
  if (id < 0) throw Error(file + ": " + key + ": no body named '" + name + "' in the MJCF");
  return id;
}

// Reads and checks a robot description file.
RobotDescription ReadDescription(const std::string& file) {
  RobotDescription desc = LoadStrict<RobotDescription>(LoadYamlFile(file), file);
  for (auto [key, value] : {std::pair{"mjcf", &desc.mjcf},
                            {"default_pose_key", &desc.default_pose_key},
                            {"pelvis", &desc.pelvis},
                            {"trunk", &desc.trunk},
                            {"feet.left.body", &desc.feet.left.body},
                            {"feet.right.body", &desc.feet.right.body}}) {
    if (value->empty()) throw Error(file + ": " + key + ": required");
  }
  return desc;
}

// The standing pose: the robot's qpos in the description's keyframe of m.
Eigen::VectorXd KeyframeQpos(const mjModel* m, const RobotDescription& desc,
                             const std::string& file) {
  const int key = mj_name2id(m, mjOBJ_KEY, desc.default_pose_key.c_str());
  if (key < 0)
    throw Error(file + ": default_pose_key: no keyframe named '" + desc.default_pose_key +
                "' in the MJCF");
  return Eigen::Map<const Eigen::VectorXd>(m->key_qpos + key * m->nq, m->nq);
}

RobotModel Describe(const RobotDescription& desc, const std::string& file, MjModelPtr model,
                    const Eigen::VectorXd& key_qpos);

}  // namespace

RobotModel LoadRobot(const std::string& description_path, const std::string& extra_worldbody) {
  const std::string& file = description_path;
  const RobotDescription desc = ReadDescription(file);
  const std::string mjcf_path =
      (fs::path(file).parent_path() / desc.mjcf).lexically_normal().string();
  if (!fs::is_regular_file(mjcf_path)) throw Error(file + ": mjcf: file not found: " + mjcf_path);
  MjModelPtr base = LoadMjcf(mjcf_path, "");
  const Eigen::VectorXd key_qpos = KeyframeQpos(base.get(), desc, file);
  MjModelPtr model =
      extra_worldbody.empty() ? std::move(base) : LoadMjcf(mjcf_path, extra_worldbody);
  return Describe(desc, file, std::move(model), key_qpos);
}

RobotModel DescribeRobot(const std::string& description_path, const mjModel* m) {
  const std::string& file = description_path;
  const RobotDescription desc = ReadDescription(file);
  const Eigen::VectorXd key_qpos = KeyframeQpos(m, desc, file);
  return Describe(desc, file, MjModelPtr(const_cast<mjModel*>(m), MjModelDeleter{false}),
                  key_qpos);
}

namespace {

// Refuses a model whose numbers would make the simulation unstable from the
// first step: a time step, masses, inertias or joint properties that are not
// finite, or negative.
void CheckModelNumbers(const mjModel* m, const std::string& file) {
  auto fail = [&](const std::string& what, double v) {
    throw Error(file + ": " + what + ": expected a finite number " +
                (what == "option timestep" ? "> 0" : ">= 0") + ", got " + fmt::format("{}", v));
  };
  auto name = [&](int type, int id) {
    const char* n = mj_id2name(m, type, id);
    return n ? "'" + std::string(n) + "'" : "#" + std::to_string(id);
  };
  if (!std::isfinite(m->opt.timestep) || m->opt.timestep <= 0)
    fail("option timestep", m->opt.timestep);
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(m->opt.gravity[i])) fail("option gravity", m->opt.gravity[i]);
  for (int b = 1; b < m->nbody; ++b) {
    if (!std::isfinite(m->body_mass[b]) || m->body_mass[b] < 0)
      fail("body " + name(mjOBJ_BODY, b) + " mass", m->body_mass[b]);
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(m->body_inertia[3 * b + i]) || m->body_inertia[3 * b + i] < 0)
        fail("body " + name(mjOBJ_BODY, b) + " inertia", m->body_inertia[3 * b + i]);
  }
  for (int j = 0; j < m->nv; ++j) {
    const std::string joint = "joint " + name(mjOBJ_JOINT, m->dof_jntid[j]);
    if (!std::isfinite(m->dof_armature[j]) || m->dof_armature[j] < 0)
      fail(joint + " armature", m->dof_armature[j]);
    if (!std::isfinite(m->dof_damping[j]) || m->dof_damping[j] < 0)
      fail(joint + " damping", m->dof_damping[j]);
  }
  for (int i = 0; i < m->nq; ++i)
    if (!std::isfinite(m->qpos0[i])) fail("qpos0", m->qpos0[i]);
}

RobotModel Describe(const RobotDescription& desc, const std::string& file, MjModelPtr model,
                    const Eigen::VectorXd& key_qpos) {
  RobotModel robot;
  robot.description_path = file;
  robot.mjcf_path = (fs::path(file).parent_path() / desc.mjcf).lexically_normal().string();
  robot.model = std::move(model);
  const mjModel* m = robot.model.get();
  CheckModelNumbers(m, robot.mjcf_path);
  for (int i = 0; i < key_qpos.size(); ++i)
    if (!std::isfinite(key_qpos[i]))
      throw Error(file + ": default_pose_key: keyframe '" + desc.default_pose_key +
                  "' has a qpos that is not finite");

  robot.pelvis = BodyId(m, desc.pelvis, file, "pelvis");
  robot.trunk = BodyId(m, desc.trunk, file, "trunk");
  if (m->body_jntnum[robot.pelvis] < 1 || m->jnt_type[m->body_jntadr[robot.pelvis]] != mjJNT_FREE ||
      m->jnt_dofadr[m->body_jntadr[robot.pelvis]] != 0)
    throw Error(file + ": pelvis: body '" + desc.pelvis +
                "' must carry the model's first joint, a free joint");
  const FootDescription* fd[2] = {&desc.feet.left, &desc.feet.right};
  for (int s = 0; s < 2; ++s) {
    const std::string key = std::string("feet.") + (s == 0 ? "left" : "right");
    FootModel& f = robot.feet[s];
    f.body_name = fd[s]->body;
    f.body = BodyId(m, f.body_name, file, key + ".body");
    f.sole_center = fd[s]->sole_center;
    f.length = fd[s]->sole_size[0];
    f.width = fd[s]->sole_size[1];
    if (f.length <= 0 || f.width <= 0)
      throw Error(file + ": " + key + ".sole_size: expected two numbers > 0");
    const double hx = f.length / 2, hy = f.width / 2;
    f.corners = {
        f.sole_center + Eigen::Vector3d(hx, hy, 0), f.sole_center + Eigen::Vector3d(hx, -hy, 0),
        f.sole_center + Eigen::Vector3d(-hx, -hy, 0), f.sole_center + Eigen::Vector3d(-hx, hy, 0)};
    f.shank_radius = 0;
    const int shank = m->body_parentid[f.body];
    for (int g = 0; g < m->ngeom; ++g) {
      const int type = m->geom_type[g];
      if (m->geom_bodyid[g] == shank &&
          (type == mjGEOM_CAPSULE || type == mjGEOM_CYLINDER || type == mjGEOM_SPHERE))
        f.shank_radius = std::max(f.shank_radius, m->geom_size[3 * g]);
    }
    if (f.shank_radius <= 0) f.shank_radius = hy;
  }

  // The robot's dofs are those of the pelvis' tree; they must come first.
  int nv_robot = 0;
  for (int j = 0; j < m->nv; ++j) {
    if (m->body_rootid[m->dof_bodyid[j]] == robot.pelvis) {
      if (j != nv_robot) throw Error(robot.mjcf_path + ": the robot's joints must come first");
      ++nv_robot;
    }
  }
  robot.nv_robot = nv_robot;
  for (int b = 1; b < m->nbody; ++b)
    if (m->body_rootid[b] == robot.pelvis) robot.mass += m->body_mass[b];

  for (const std::string& name : desc.upper_body_joints) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (j < 0) throw Error(file + ": upper_body_joints: no joint named '" + name + "'");
    int n = m->jnt_type[j] == mjJNT_BALL ? 3 : m->jnt_type[j] == mjJNT_FREE ? 6 : 1;
    for (int k = 0; k < n; ++k) robot.upper_body_dofs.push_back(m->jnt_dofadr[j] + k);
  }

  robot.default_qpos = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  robot.default_qpos.head(key_qpos.size()) = key_qpos;
  MjDataPtr d(mj_makeData(m));
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = robot.default_qpos[i];
  mj_forward(m, d.get());
  robot.standing_com_height = d->subtree_com[3 * robot.pelvis + 2];
  robot.standing_pelvis_height = d->xpos[3 * robot.pelvis + 2];

  // Leg length: hip joint to sole centre with the joints at zero (straight
  // legs); and the hips' height above the soles when standing.
  auto hip_of = [&](int b) {
    while (m->body_parentid[b] != robot.pelvis && m->body_parentid[b] > 0) b = m->body_parentid[b];
    return b;
  };
  auto sole = [&](const mjData* dd, const FootModel& f) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(dd->xmat + 9 * f.body);
    return Eigen::Vector3d(Eigen::Map<const Eigen::Vector3d>(dd->xpos + 3 * f.body) +
                           R * f.sole_center);
  };
  for (const FootModel& f : robot.feet) {
    const int hip = hip_of(f.body);
    const double z = d->xpos[3 * hip + 2] - sole(d.get(), f).z();
    robot.standing_hip_height = std::max(robot.standing_hip_height, z);
  }
  robot.default_stance = (sole(d.get(), robot.feet[0]) - sole(d.get(), robot.feet[1])).head<2>();
  // Leg twist dofs: in each leg's chain, those turning about an axis within
  // 25° of vertical in the standing pose (a ball joint's local z when its
  // body stands upright, a hinge whose axis is vertical).
  for (FootModel& f : robot.feet) {
    for (int b = f.body; b > 0 && b != robot.pelvis; b = m->body_parentid[b]) {
      for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
        const int dof = m->jnt_dofadr[j];
        if (m->jnt_type[j] == mjJNT_HINGE) {
          if (std::abs(d->xaxis[3 * j + 2]) > std::cos(25 * M_PI / 180))
            f.twist_dofs.push_back(dof);
        } else if (m->jnt_type[j] == mjJNT_BALL) {
          for (int k = 0; k < 3; ++k)  // column k of the body's rotation: its local axis k
            if (std::abs(d->xmat[9 * b + 6 + k]) > std::cos(25 * M_PI / 180))
              f.twist_dofs.push_back(dof + k);
        }
      }
    }
    std::sort(f.twist_dofs.begin(), f.twist_dofs.end());
  }
  MjDataPtr zero(mj_makeData(m));
  mj_forward(m, zero.get());
  robot.leg_length = 1e9;
  for (const FootModel& f : robot.feet) {
    const int hip = hip_of(f.body);
    const Eigen::Vector3d h = Eigen::Map<const Eigen::Vector3d>(zero->xpos + 3 * hip);
    robot.leg_length = std::min(robot.leg_length, (h - sole(zero.get(), f)).norm());
  }

  // Each motor must drive exactly one of the robot's dofs.
  robot.torque_limit = Eigen::VectorXd::Zero(nv_robot);
  if (m->nactuator != m->nu)
    throw Error(robot.mjcf_path + ": every actuator must take exactly one control");
  for (int a = 0; a < m->nactuator; ++a) {
    int dof = -1;
    double gear = 0;
    const int out = m->actuator_outadr[a];
    if (m->actuator_ctrlnum[a] != 1 || m->actuator_ctrladr[a] != a || m->actuator_outnum[a] != 1)
      dof = -2;
    // The sparse moment row of the actuator's one force output.
    for (int k = 0; dof != -2 && k < d->moment_rownnz[out]; ++k) {
      const int j = d->moment_colind[d->moment_rowadr[out] + k];
      const double moment = d->actuator_moment[d->moment_rowadr[out] + k];
      if (std::abs(moment) > 1e-12) {
        if (dof >= 0) dof = -2;
        if (dof == -1) dof = j, gear = moment;
      }
    }
    const char* name = mj_id2name(m, mjOBJ_ACTUATOR, a);
    if (dof < 0 || dof >= nv_robot)
      throw Error(robot.mjcf_path + ": actuator '" + (name ? name : "?") +
                  "' must drive exactly one of the robot's dofs");
    robot.actuator_dof.push_back(dof);
    robot.actuator_gear.push_back(gear);
    double limit = std::numeric_limits<double>::infinity();
    if (m->actuator_ctrllimited[a])
      limit = std::max(std::abs(m->actuator_ctrlrange[2 * a]),
                       std::abs(m->actuator_ctrlrange[2 * a + 1])) *
              std::abs(gear);
    robot.torque_limit[dof] = limit;
  }
  for (int j = 6; j < nv_robot; ++j)
    if (robot.torque_limit[j] == 0)
      throw Error(robot.mjcf_path + ": dof " + std::to_string(j) + " has no motor");
  return robot;
}

}  // namespace

RobotState::RobotState(int nv)
    : A(Matrix6Xd::Zero(6, nv)), qvel(Eigen::VectorXd::Zero(nv)), pose_error(Eigen::VectorXd::Zero(nv)) {
  // Nothing is left uninitialised: a state read before it is first computed
  // is zero, not whatever the heap held.
  com.setZero();
  com_vel.setZero();
  l.setZero();
  k.setZero();
  A_dot_qvel.setZero();
  pelvis_rotation.setIdentity();
  pelvis_position.setZero();
  for (auto& f : feet) {
    f.position.setZero();
    f.rotation.setIdentity();
    f.velocity.setZero();
    f.jacobian.setZero(6, nv);
    f.bias.setZero();
    for (auto& c : f.corners) c.setZero();
  }
}

RobotStateWorkspace::RobotStateWorkspace(const RobotModel& robot)
    : M(RowMatrixXd::Zero(6, robot.m()->nv)), jacp(3, robot.m()->nv), jacr(3, robot.m()->nv) {
  const mjModel* m = robot.m();
  for (const auto& f : robot.feet) {
    std::vector<int> chain;
    int b = f.body;
    while (b > 0 && m->body_dofnum[b] == 0) b = m->body_parentid[b];
    for (int j = b > 0 ? m->body_dofadr[b] + m->body_dofnum[b] - 1 : -1; j >= 0;
         j = m->dof_parentid[j])
      chain.push_back(j);
    foot_chain.push_back(chain);
  }
}

void ComputeCentroidalMomentumMatrix(const mjModel* m, const mjData* d, double mass,
                                     const Eigen::Ref<const RowMatrixXd>& M, Matrix6Xd* A,
                                     Vector6d* A_dot_qvel) {
  // The free root's 6 motion axes S (com-based, [angular; linear]) span all
  // spatial directions: its rows of M q̈ + qfrc_bias are Sᵀ times the whole
  // body's spatial momentum rate about the CoM, so A = S⁻ᵀ M_root.
  const int n = static_cast<int>(A->cols());
  Eigen::Matrix<double, 6, 6> S;
  for (int j = 0; j < 6; ++j) S.col(j) = Eigen::Map<const Vector6d>(d->cdof + 6 * j);
  const Eigen::Matrix<double, 6, 6> S_inv_T = S.transpose().inverse();
  A->topRows<3>().noalias() = S_inv_T.bottomRows<3>() * M.topLeftCorner(6, n);
  A->bottomRows<3>().noalias() = S_inv_T.topRows<3>() * M.topLeftCorner(6, n);
  const Vector6d f = S_inv_T * Eigen::Map<const Vector6d>(d->qfrc_bias);
  const Eigen::Vector3d g(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
  A_dot_qvel->head<3>() = f.tail<3>() + mass * g;  // qfrc_bias carries -m g
  A_dot_qvel->tail<3>() = f.head<3>();
}

void ComputeRobotState(const RobotModel& robot, const mjData* d, RobotStateWorkspace* ws,
                       RobotState* s) {
  const mjModel* m = robot.m();
  const int n = robot.nv();
  s->time = d->time;
  s->qvel = Eigen::Map<const Eigen::VectorXd>(d->qvel, n);
  for (int j = 0; j < m->njnt; ++j) {
    const int dof = m->jnt_dofadr[j], adr = m->jnt_qposadr[j];
    if (dof >= n) break;
    switch (m->jnt_type[j]) {
      case mjJNT_FREE:
        for (int i = 0; i < 6; ++i) s->pose_error[dof + i] = 0;
        break;
      case mjJNT_BALL:
        mju_subQuat(s->pose_error.data() + dof, robot.default_qpos.data() + adr, d->qpos + adr);
        break;
      default:
        s->pose_error[dof] = robot.default_qpos[adr] - d->qpos[adr];
    }
  }
  // M's free-joint rows, read from MuJoCo's sparse lower triangle (row i
  // holds M(i, c) for i's ancestors c, in increasing c): the root's dofs are
  // the first columns of every robot dof's row. No dense nv x nv M needed.
  for (int i = 0; i < m->nv; ++i) {
    const int adr = m->M_rowadr[i], end = adr + m->M_rownnz[i];
    for (int a = adr; a < end; ++a) {
      const int c = m->M_colind[a];
      if (c >= 6) break;
      ws->M(c, i) = d->M[a];
      if (i < 6) ws->M(i, c) = d->M[a];
    }
  }
  ComputeCentroidalMomentumMatrix(m, d, robot.mass, ws->M, &s->A, &s->A_dot_qvel);
  s->com = Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * robot.pelvis);
  const Vector6d h = s->A * s->qvel;
  s->l = h.head<3>();
  s->k = h.tail<3>();
  s->com_vel = s->l / robot.mass;
  s->pelvis_position = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * robot.pelvis);
  s->pelvis_rotation =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * robot.pelvis);

  const Eigen::Vector3d origin =
      Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * m->body_rootid[robot.pelvis]);
  for (int side = 0; side < 2; ++side) {
    const FootModel& fm = robot.feet[side];
    FootState& f = s->feet[side];
    const int b = fm.body;
    f.rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * b);
    const Eigen::Vector3d xb = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * b);
    f.position = xb + f.rotation * fm.sole_center;
    for (int c = 0; c < 4; ++c) f.corners[c] = xb + f.rotation * fm.corners[c];
    mj_jac(m, d, ws->jacp.data(), ws->jacr.data(), f.position.data(), b);
    f.jacobian.topRows<3>() = ws->jacp.leftCols(n);
    f.jacobian.bottomRows<3>() = ws->jacr.leftCols(n);
    f.velocity = f.jacobian * s->qvel;

    // J̇q̇ from the com-based bias acceleration Σ ċdof q̇ along the chain.
    Vector6d acc = Vector6d::Zero();  // [angular; linear at origin]
    for (int j : ws->foot_chain[side])
      acc += Eigen::Map<const Vector6d>(d->cdof_dot + 6 * j) * d->qvel[j];
    const Eigen::Vector3d w = Eigen::Map<const Eigen::Vector3d>(d->cvel + 6 * b);
    const Eigen::Vector3d v_origin = Eigen::Map<const Eigen::Vector3d>(d->cvel + 6 * b + 3);
    const Eigen::Vector3d r = f.position - origin;
    const Eigen::Vector3d v_point = v_origin + w.cross(r);
    f.bias.head<3>() = acc.tail<3>() + acc.head<3>().cross(r) + w.cross(v_point);
    f.bias.tail<3>() = acc.head<3>();

    f.contact = false;
    for (int c = 0; c < d->ncon; ++c) {
      const int b1 = m->geom_bodyid[d->contact[c].geom1];
      const int b2 = m->geom_bodyid[d->contact[c].geom2];
      if ((b1 == b && b2 == 0) || (b2 == b && b1 == 0)) f.contact = true;
    }
  }
}

}  // namespace mstep

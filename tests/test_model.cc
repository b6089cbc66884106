// Checks of the humanoid56 MJCF model: mass, size, dof/actuator layout, the "stand"
// keyframe's foot contacts and the collision filter between the legs.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#ifndef MSTEP_SOURCE_DIR
#error "MSTEP_SOURCE_DIR must be defined (path of the source tree, as a string literal)"
#endif

namespace {

constexpr const char* kModelPath = MSTEP_SOURCE_DIR "/models/humanoid56.xml";

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

class HumanoidModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char error[1024] = "";
    model_.reset(mj_loadXML(kModelPath, nullptr, error, sizeof(error)));
    ASSERT_NE(model_, nullptr) << "MuJoCo failed to load " << kModelPath << ": " << error;
    ASSERT_EQ(error[0], '\0') << "MuJoCo warning while loading " << kModelPath << ": " << error;
    data_.reset(mj_makeData(model_.get()));
    ASSERT_NE(data_, nullptr);
  }

  int Id(mjtObj type, const char* name) const {
    const int id = mj_name2id(model_.get(), type, name);
    EXPECT_GE(id, 0) << "missing object '" << name << "'";
    return id;
  }

  // Resets to keyframe "stand" and runs mj_forward (kinematics + collision).
  void ForwardStand() {
    const int key = Id(mjOBJ_KEY, "stand");
    ASSERT_GE(key, 0);
    mj_resetDataKeyframe(model_.get(), data_.get(), key);
    mj_forward(model_.get(), data_.get());
  }

  // MuJoCo's contype/conaffinity filter: two geoms can collide if either one's contype
  // shares a bit with the other's conaffinity.
  bool FilterAllows(int g1, int g2) const {
    const mjModel* m = model_.get();
    return (m->geom_contype[g1] & m->geom_conaffinity[g2]) ||
           (m->geom_contype[g2] & m->geom_conaffinity[g1]);
  }

  // MuJoCo also never collides geoms on the same body or on parent/child bodies
  // (compared through their weld bodies; the world as a parent does not count).
  bool ParentFilterExcludes(int g1, int g2) const {
    const mjModel* m = model_.get();
    const int b1 = m->body_weldid[m->geom_bodyid[g1]];
    const int b2 = m->body_weldid[m->geom_bodyid[g2]];
    if (b1 == b2) return true;
    const int p1 = m->body_weldid[m->body_parentid[b1]];
    const int p2 = m->body_weldid[m->body_parentid[b2]];
    return (p1 == b2 && b2 != 0) || (p2 == b1 && b1 != 0);
  }

  ModelPtr model_;
  DataPtr data_;
};

// One MuJoCo: the library the C++ core runs on is the release the Python
// `mujoco` package reports, and the headers it was compiled with match it.
TEST(MujocoVersion, CoreAndPythonPackageReportTheSameRelease) {
  const std::string cmd = std::string("'") + MSTEP_PYTHON_EXECUTABLE +
                          "' -c 'import mujoco; print(mujoco.__version__)' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[256] = "";
  std::string out;
  while (std::fgets(buf, sizeof(buf), p)) out += buf;
  ASSERT_EQ(pclose(p), 0) << out;
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  EXPECT_EQ(out, mj_versionString());
  EXPECT_EQ(mj_version(), mjVERSION_HEADER);
}

TEST_F(HumanoidModelTest, TotalMassIs56kg) {
  EXPECT_NEAR(mj_getTotalmass(model_.get()), 56.0, 1.0);
}

TEST_F(HumanoidModelTest, Dimensions) {
  const mjModel* m = model_.get();
  EXPECT_EQ(m->nq, 49);
  EXPECT_EQ(m->nv, 39);
  EXPECT_EQ(m->nu, 33);
  EXPECT_EQ(m->njnt, 16);
  EXPECT_EQ(m->nbody, 17);  // world + 16 bodies
}

TEST_F(HumanoidModelTest, JointTypes) {
  const mjModel* m = model_.get();
  int nfree = 0, nball = 0, nhinge = 0;
  for (int j = 0; j < m->njnt; ++j) {
    switch (m->jnt_type[j]) {
      case mjJNT_FREE:
        ++nfree;
        break;
      case mjJNT_BALL:
        ++nball;
        break;
      case mjJNT_HINGE:
        ++nhinge;
        break;
      default:
        ADD_FAILURE() << "unexpected joint type for " << mj_id2name(m, mjOBJ_JOINT, j);
    }
  }
  EXPECT_EQ(nfree, 1);
  EXPECT_EQ(nball, 9);
  EXPECT_EQ(nhinge, 6);

  const int root = Id(mjOBJ_JOINT, "root");
  ASSERT_GE(root, 0);
  EXPECT_EQ(m->jnt_type[root], mjJNT_FREE);
  EXPECT_EQ(m->jnt_bodyid[root], Id(mjOBJ_BODY, "pelvis"));

  for (const char* name : {"waist", "chest", "neck", "shoulder_left", "shoulder_right", "hip_left",
                           "hip_right", "ankle_left", "ankle_right"}) {
    const int j = Id(mjOBJ_JOINT, name);
    if (j >= 0) {
      EXPECT_EQ(m->jnt_type[j], mjJNT_BALL) << name;
    }
  }
  for (const char* name :
       {"elbow_left", "elbow_right", "wrist_left", "wrist_right", "knee_left", "knee_right"}) {
    const int j = Id(mjOBJ_JOINT, name);
    if (j >= 0) {
      EXPECT_EQ(m->jnt_type[j], mjJNT_HINGE) << name;
    }
  }
}

TEST_F(HumanoidModelTest, StandingHeightIs150cm) {
  ForwardStand();
  const int head = Id(mjOBJ_GEOM, "head");
  const int floor = Id(mjOBJ_GEOM, "floor");
  ASSERT_GE(head, 0);
  ASSERT_GE(floor, 0);
  ASSERT_EQ(model_->geom_type[head], mjGEOM_SPHERE);
  const double top = data_->geom_xpos[3 * head + 2] + model_->geom_size[3 * head];
  const double floor_z = data_->geom_xpos[3 * floor + 2];
  EXPECT_NEAR(top - floor_z, 1.50, 0.02);
}

TEST_F(HumanoidModelTest, StandKeyframeOnlySolesTouchFloor) {
  ForwardStand();
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  const int floor = Id(mjOBJ_GEOM, "floor");
  const int sole[2] = {Id(mjOBJ_GEOM, "sole_left"), Id(mjOBJ_GEOM, "sole_right")};
  ASSERT_GE(floor, 0);
  ASSERT_GE(sole[0], 0);
  ASSERT_GE(sole[1], 0);

  int sole_contacts[2] = {0, 0};
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const char* n1 = mj_id2name(m, mjOBJ_GEOM, c.geom1);
    const char* n2 = mj_id2name(m, mjOBJ_GEOM, c.geom2);
    const std::string pair = std::string(n1 ? n1 : "?") + " - " + (n2 ? n2 : "?");
    if (c.geom1 != floor && c.geom2 != floor) {
      ADD_FAILURE() << "unexpected self-contact in stand pose: " << pair;
      continue;
    }
    const int other = c.geom1 == floor ? c.geom2 : c.geom1;
    bool is_sole = false;
    for (int s = 0; s < 2; ++s) {
      if (other == sole[s]) {
        is_sole = true;
        ++sole_contacts[s];
        EXPECT_LT(-c.dist, 0.002) << "sole penetration too deep: " << pair;
      }
    }
    EXPECT_TRUE(is_sole) << "non-sole geom touches the floor: " << pair;
  }
  EXPECT_GT(sole_contacts[0], 0) << "left sole does not touch the floor";
  EXPECT_GT(sole_contacts[1], 0) << "right sole does not touch the floor";
}

TEST_F(HumanoidModelTest, SoleGeometry) {
  const mjModel* m = model_.get();
  for (const char* side : {"left", "right"}) {
    const int g = Id(mjOBJ_GEOM, (std::string("sole_") + side).c_str());
    const int foot = Id(mjOBJ_BODY, (std::string("foot_") + side).c_str());
    ASSERT_GE(g, 0);
    ASSERT_GE(foot, 0);
    EXPECT_EQ(m->geom_type[g], mjGEOM_BOX);
    EXPECT_EQ(m->geom_bodyid[g], foot);
    EXPECT_NEAR(2 * m->geom_size[3 * g + 0], 0.22, 1e-9);
    EXPECT_NEAR(2 * m->geom_size[3 * g + 1], 0.09, 1e-9);
    // Bottom-face centre in the foot frame; must match sole_center in humanoid56.yaml.
    EXPECT_NEAR(m->geom_pos[3 * g + 0], 0.05, 1e-9);
    EXPECT_NEAR(m->geom_pos[3 * g + 1], 0.0, 1e-9);
    EXPECT_NEAR(m->geom_pos[3 * g + 2] - m->geom_size[3 * g + 2], -0.0585, 1e-9);
    // The sole is the foot's only collision geom.
    for (int i = 0; i < m->ngeom; ++i) {
      if (i != g && m->geom_bodyid[i] == foot) {
        EXPECT_EQ(m->geom_contype[i] | m->geom_conaffinity[i], 0)
            << "extra collision geom on foot_" << side;
      }
    }
  }
}

TEST_F(HumanoidModelTest, LegsCanCollideWithEachOther) {
  struct Pair {
    const char* a;
    const char* b;
  };
  const Pair pairs[] = {
      {"thigh_left", "thigh_right"}, {"shank_left", "shank_right"}, {"sole_left", "sole_right"},
      {"sole_left", "shank_right"},  {"sole_right", "shank_left"},  {"thigh_left", "shank_right"},
  };
  for (const Pair& p : pairs) {
    const int a = Id(mjOBJ_GEOM, p.a);
    const int b = Id(mjOBJ_GEOM, p.b);
    if (a < 0 || b < 0) continue;
    EXPECT_TRUE(FilterAllows(a, b)) << p.a << " / " << p.b << " excluded by contype/conaffinity";
    EXPECT_FALSE(ParentFilterExcludes(a, b)) << p.a << " / " << p.b << " excluded as parent/child";
  }
  // Legs and upper body must also hit the floor.
  const int floor = Id(mjOBJ_GEOM, "floor");
  for (const char* g : {"thigh_left", "shank_right", "sole_left", "sole_right", "pelvis", "chest",
                        "head", "hand_left", "forearm_right"}) {
    const int id = Id(mjOBJ_GEOM, g);
    if (id >= 0 && floor >= 0) {
      EXPECT_TRUE(FilterAllows(id, floor)) << g << " / floor";
    }
  }
}

TEST_F(HumanoidModelTest, CrossedLegsProduceLegLegContact) {
  ForwardStand();
  const mjModel* m = model_.get();
  const int hip = Id(mjOBJ_JOINT, "hip_left");
  ASSERT_GE(hip, 0);
  // Swing the left leg towards -y (rotation about x) so that it crosses the right leg.
  const double a = -0.4;
  mjtNum* q = data_->qpos + m->jnt_qposadr[hip];
  q[0] = std::cos(a / 2);
  q[1] = std::sin(a / 2);
  q[2] = 0;
  q[3] = 0;
  mj_forward(m, data_.get());

  auto is_leg = [&](int g, const char* side) {
    const std::string n = mj_id2name(m, mjOBJ_GEOM, g) ? mj_id2name(m, mjOBJ_GEOM, g) : "";
    const std::string suffix = std::string("_") + side;
    return n.size() > suffix.size() &&
           n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0 &&
           (n.rfind("thigh", 0) == 0 || n.rfind("shank", 0) == 0 || n.rfind("sole", 0) == 0);
  };
  int leg_leg = 0;
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& c = data_->contact[i];
    if ((is_leg(c.geom1, "left") && is_leg(c.geom2, "right")) ||
        (is_leg(c.geom1, "right") && is_leg(c.geom2, "left"))) {
      ++leg_leg;
    }
  }
  EXPECT_GT(leg_leg, 0) << "crossing the legs produced no leg-leg contact";
}

TEST_F(HumanoidModelTest, EveryActuatedDofHasExactlyOneMotor) {
  const mjModel* m = model_.get();
  ASSERT_EQ(m->nu, m->nv - 6);
  // Evaluate the moments in the stand pose (non-identity ball-joint quaternions).
  ForwardStand();
  const mjData* d = data_.get();

  std::vector<int> motors_per_dof(m->nv, 0);
  for (int i = 0; i < m->nu; ++i) {
    const char* name = mj_id2name(m, mjOBJ_ACTUATOR, i);
    const std::string n = name ? name : "?";
    EXPECT_EQ(m->actuator_trntype[i], mjTRN_JOINT) << n;
    EXPECT_EQ(m->actuator_dyntype[i], mjDYN_NONE) << n;
    EXPECT_EQ(m->actuator_gaintype[i], mjGAIN_FIXED) << n;
    EXPECT_EQ(m->actuator_biastype[i], mjBIAS_NONE) << n;
    EXPECT_DOUBLE_EQ(m->actuator_gainprm[i * mjNGAIN], 1.0) << n;
    EXPECT_TRUE(m->actuator_ctrllimited[i]) << n;
    EXPECT_GT(m->actuator_ctrlrange[2 * i + 1], 0.0) << n;
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * i], -m->actuator_ctrlrange[2 * i + 1]) << n;
    const int jnt = m->actuator_trnid[2 * i];
    ASSERT_GE(jnt, 0) << n;
    EXPECT_NE(m->jnt_type[jnt], mjJNT_FREE) << n;

    int nonzero = 0;
    const int out = m->actuator_outadr[i];
    for (int k = 0; k < d->moment_rownnz[out]; ++k) {
      const int v = d->moment_colind[d->moment_rowadr[out] + k];
      const double moment = d->actuator_moment[d->moment_rowadr[out] + k];
      if (moment != 0.0) {
        ++nonzero;
        ++motors_per_dof[v];
        EXPECT_EQ(v, 6 + i) << n << " drives dof " << v << ", expected dof order";
        EXPECT_NEAR(moment, 1.0, 1e-12) << n;
        EXPECT_EQ(m->dof_jntid[v], jnt) << n;
      }
    }
    EXPECT_EQ(nonzero, 1) << n << " should drive exactly one dof";
  }
  for (int v = 0; v < 6; ++v) EXPECT_EQ(motors_per_dof[v], 0) << "root dof " << v << " actuated";
  for (int v = 6; v < m->nv; ++v) EXPECT_EQ(motors_per_dof[v], 1) << "dof " << v;
}

TEST_F(HumanoidModelTest, JointLimitsAndDamping) {
  const mjModel* m = model_.get();
  const int root = Id(mjOBJ_JOINT, "root");
  ASSERT_GE(root, 0);
  for (int v = m->jnt_dofadr[root]; v < m->jnt_dofadr[root] + 6; ++v) {
    EXPECT_EQ(m->dof_damping[v], 0.0);
    EXPECT_EQ(m->dof_armature[v], 0.0);
  }
  for (int j = 0; j < m->njnt; ++j) {
    if (j == root) continue;
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    EXPECT_TRUE(m->jnt_limited[j]) << name;
    EXPECT_GT(m->dof_damping[m->jnt_dofadr[j]], 0.0) << name;
    EXPECT_GT(m->dof_armature[m->jnt_dofadr[j]], 0.0) << name;
  }
  // Knee: positive angle flexes (shank swings backward, i.e. the ankle moves to -x).
  const int knee = Id(mjOBJ_JOINT, "knee_left");
  const int foot = Id(mjOBJ_BODY, "foot_left");
  ASSERT_GE(knee, 0);
  ASSERT_GE(foot, 0);
  mj_resetData(m, data_.get());
  mj_kinematics(m, data_.get());
  const double x0 = data_->xpos[3 * foot];
  data_->qpos[m->jnt_qposadr[knee]] = 0.5;
  mj_kinematics(m, data_.get());
  EXPECT_LT(data_->xpos[3 * foot], x0 - 0.1);
}

}  // namespace

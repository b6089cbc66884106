"""The TSID baseline: its Pinocchio model is MuJoCo's, and it balances as a QP of TSID's should."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

import mstep

pin = pytest.importorskip("pinocchio", reason="the baselines extra: pip install 'mstep[baselines]'")
baselines = pytest.importorskip("mstep.baselines")

ROOT = Path(__file__).resolve().parents[2]


def random_state(model: mujoco.MjModel, data: mujoco.MjData, seed: int) -> None:
    rng = np.random.default_rng(seed)
    data.qpos[:] = model.qpos0
    for j in range(model.njnt):
        a = model.jnt_qposadr[j]
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            data.qpos[a:a + 3] = rng.normal(size=3)
            quat = rng.normal(size=4)
            data.qpos[a + 3:a + 7] = quat / np.linalg.norm(quat)
        elif model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
            quat = rng.normal(size=4)
            data.qpos[a:a + 4] = quat / np.linalg.norm(quat)
        else:
            data.qpos[a] = 0.5 * rng.normal()
    data.qvel[:] = rng.normal(size=model.nv)
    data.ctrl[:] = 0
    mujoco.mj_forward(model, data)


@pytest.mark.parametrize("description", ["humanoid56", "unitree_g1"])
def test_the_pinocchio_model_has_mujocos_dynamics(description):
    robot = mstep.load_robot(ROOT / "models" / f"{description}.yaml")
    model = robot.make_model()
    data = mujoco.MjData(model)
    pm = baselines.pinocchio_model(robot, model)
    pd = pm.createData()
    random_state(model, data, seed=3)
    q, v = baselines.pinocchio_state(model, data)
    # The mass matrix, once MuJoCo's free-joint velocity (world frame) is turned into
    # Pinocchio's (body frame): v_mujoco = T v_pinocchio.
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, data.qpos[3:7])
    T = np.eye(model.nv)
    T[:3, :3] = rotation.reshape(3, 3)
    M = pin.crba(pm, pd, q)
    M = np.triu(M) + np.triu(M, 1).T
    M_mujoco = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M_mujoco)
    assert np.allclose(T.T @ M_mujoco @ T, M, atol=1e-9 * np.abs(M).max())
    assert np.allclose(pin.centerOfMass(pm, pd, q), data.subtree_com[1], atol=1e-12)
    # Free fall under MuJoCo's passive forces (no contact): the same accelerations.
    tau = T.T @ data.qfrc_passive
    a = pin.aba(pm, pd, q, v, tau)
    a_mujoco = a.copy()
    a_mujoco[:3] = T[:3, :3] @ (a[:3] + np.cross(v[3:6], v[:3]))  # the classical acceleration
    assert np.allclose(a_mujoco, data.qacc_smooth, atol=1e-9 * np.abs(data.qacc_smooth).max())


def balance(force: float, heading: float = 0.0, sim_time: float = 4.0,
            gains: baselines.TsidGains | None = None):
    robot = mstep.load_robot()
    model = robot.make_model()
    data = mujoco.MjData(model)
    pushes = [mstep.Push(force, 0.5, heading, 1.0)] if force else []
    referee = mstep.Referee(model, data, pushes=pushes)
    referee.reset()
    controller = baselines.TaskSpaceInverseDynamics(model, data, robot, gains)
    corner_forces = []
    while data.time < sim_time and not referee.fallen:
        referee.step()
        controller.step()
        assert np.all(np.isfinite(data.ctrl))
        corner_forces.append(controller.forces.copy())
        mujoco.mj_step(model, data)
    return referee.summary(), np.array(corner_forces)


def test_the_tsid_balance_stands_still_within_its_friction_pyramids():
    summary, forces = balance(0.0)
    assert summary.recovered
    assert np.linalg.norm(summary.final_com - summary.initial_com) < 0.005
    f = forces.reshape(len(forces), -1, 3)
    g = baselines.TsidGains()
    assert (f[..., 2] >= g.f_min - 1e-6).all()
    assert (np.abs(f[..., :2]) <= g.friction * f[..., 2:3] + 1e-6).all()
    # The corners carry the robot's weight.
    weight = mstep.load_robot().mass * 9.81
    assert f[-1, :, 2].sum() == pytest.approx(weight, rel=0.02)


def test_the_tsid_balance_recovers_a_small_push_and_is_no_stepper():
    small, _ = balance(30.0)
    assert small.recovered and small.steps == ()
    # mstep recovers 120 N forward with a step; the balance QP, which cannot step, falls.
    big, _ = balance(120.0)
    assert big.fell and not big.recovered


def test_a_robot_with_an_unactuated_joint_is_refused(tmp_path):
    robot = mstep.load_robot()
    model = robot.make_model()
    model.actuator_gear[0, 0] = 0.0  # the first motor drives nothing
    data = mujoco.MjData(model)
    with pytest.raises(ValueError, match="TSID actuates every joint"):
        baselines.TaskSpaceInverseDynamics(model, data, robot)

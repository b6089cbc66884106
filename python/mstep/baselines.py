"""Baselines to compare mstep with, run under :class:`mstep.Referee`.

``TaskSpaceInverseDynamics`` is the whole-body balance controller of the TSID library
(stack-of-tasks/tsid, its biped examples), on Pinocchio: one QP a control tick over the joint
accelerations and the contact forces at the soles' corners, with the floating base's
dynamics and both feet's 6D contacts as equalities, friction pyramids, force and torque bounds
as inequalities, and a CoM task, a posture task and a force regularisation as weighted costs,
solved by Goldfarb and Idnani's dual active-set method (``quadprog``; TSID uses the same
method, eiquadprog). It balances in place and never steps. TSID's own Python wheels do not run
with the Pinocchio wheels on PyPI (README, "Dependencies"); the formulation is TSID's
``InverseDynamicsFormulationAccForce`` with ``Contact6d``, ``TaskComEquality``,
``TaskJointPosture`` and ``TaskActuationBounds`` (see ``TsidGains`` for the gains).

Needs the ``baselines`` extra: ``pip install 'mstep[baselines]'`` (Pinocchio and quadprog).
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from typing import Any

import numpy as np

import mujoco

__all__ = ["TsidGains", "TaskSpaceInverseDynamics", "actuator_moments", "pinocchio_model",
           "pinocchio_state", "tsid_balance"]


def _imports() -> tuple[Any, Any]:
    try:
        import pinocchio
        import quadprog
    except ImportError as e:
        raise ImportError(f"mstep.baselines needs Pinocchio and quadprog: pip install "
                          f"'mstep[baselines]' ({e})") from e
    return pinocchio, quadprog


@dataclass(frozen=True)
class TsidGains:
    """The QP's gains. Its tasks, weights of the force regularisation and contact gains are
    those of TSID's biped examples (``exercizes/tsid_biped.py`` with ``romeo_conf.py``); with
    their CoM and posture gains (kp_com 10, kp_posture 1, w_posture 1e-4) humanoid56 recovers no
    push of 20 N or more, the upper body folding over. The CoM and posture gains below were
    searched on pushes (README, "Against TSID's balance QP"). The friction is the floor's
    (mstep's 0.8 for its 1.0), the torque bounds the motors' (MuJoCo clamps to them)."""

    kp_com: float = 100.0  # 1/s^2; every damping is 2 sqrt(kp), as in TSID's examples
    kp_posture: float = 10.0  # 1/s^2, on every actuated joint
    kp_contact: float = 10.0  # 1/s^2: the feet held where they stand
    w_com: float = 1.0
    w_posture: float = 1e-1
    w_force_ref: float = 1e-5  # the corners' forces regularised toward 0
    friction: float = 0.8  # the pyramid's mu
    f_min: float = 5.0  # N, normal force at each corner
    f_max: float = 1000.0
    regularisation: float = 1e-8  # on every variable: keeps the QP's Hessian positive definite


def actuator_moments(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The actuators' moment arms as a dense (nu, nv) matrix: qfrc_actuator = moments.T @ ctrl
    for motors (for the robots mstep runs, whose actuators are all motors, at this state)."""
    mujoco.mj_forward(model, data)
    moments = np.zeros((model.nu, model.nv))
    for i in range(model.nu):
        a = data.moment_rowadr[i]
        for k in range(data.moment_rownnz[i]):
            moments[i, data.moment_colind[a + k]] = data.actuator_moment[a + k]
    return moments


def pinocchio_model(robot: Any, model: mujoco.MjModel) -> Any:
    """The Pinocchio model of a robot description's MJCF (the model mstep runs), its rotor
    inertias set from MuJoCo's armature, checked against ``model``."""
    pin, _ = _imports()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "robot.xml")
        with open(path, "w") as f:
            f.write(robot.mjcf_xml)
        pm = pin.buildModelFromMJCF(path)
    if (pm.nq, pm.nv) != (model.nq, model.nv):
        raise ValueError(f"{robot.description_path}: Pinocchio reads nq {pm.nq}, nv {pm.nv} "
                         f"from the MJCF, MuJoCo nq {model.nq}, nv {model.nv}")
    pm.armature[:] = model.dof_armature
    return pm


def pinocchio_state(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """(q, v) in Pinocchio's conventions: quaternions (x, y, z, w), not MuJoCo's (w, x, y, z);
    the free joint's linear velocity in the body frame, not the world's."""
    q = data.qpos.copy()
    v = data.qvel.copy()
    for j in range(model.njnt):
        a, b, kind = model.jnt_qposadr[j], model.jnt_dofadr[j], model.jnt_type[j]
        if kind == mujoco.mjtJoint.mjJNT_FREE:
            q[a + 3:a + 6], q[a + 6] = data.qpos[a + 4:a + 7], data.qpos[a + 3]
            rotation = np.zeros(9)
            mujoco.mju_quat2Mat(rotation, data.qpos[a + 3:a + 7])
            v[b:b + 3] = rotation.reshape(3, 3).T @ data.qvel[b:b + 3]
        elif kind == mujoco.mjtJoint.mjJNT_BALL:
            q[a:a + 3], q[a + 3] = data.qpos[a + 1:a + 4], data.qpos[a]
    return q, v


class TaskSpaceInverseDynamics:
    """TSID's balance QP driving a MuJoCo model: call :meth:`step` before each ``mj_step``.

    ``robot`` is the :class:`mstep.Robot` the model was made from; the CoM, the posture and the
    feet are held where they are when it is made (after ``Referee.reset()``, the standing
    pose). Every robot joint must have a motor (TSID's model actuates them all).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, robot: Any,
                 gains: TsidGains | None = None) -> None:
        pin, self._quadprog = _imports()
        self._pin = pin
        self.model, self.data, self.gains = model, data, gains or TsidGains()
        self.pm = pinocchio_model(robot, model)
        self.pd = self.pm.createData()
        nv = model.nv
        moment = actuator_moments(model, data)
        passive = [j for j in range(6, nv) if not moment[:, j].any()]
        if passive:
            raise ValueError(f"{robot.description_path}: TSID actuates every joint; dofs "
                             f"{passive} have no motor")
        self._to_ctrl = np.linalg.pinv(moment.T)[:, 6:]
        limited = model.actuator_ctrllimited.astype(bool)
        # Each dof's torque bounds, from its motor's ctrl range and gear.
        tau_max = np.full(nv - 6, np.inf)
        for i in range(model.nu):
            j = int(np.flatnonzero(moment[i])[0])
            if limited[i]:
                tau_max[j - 6] = min(tau_max[j - 6],
                                     np.abs(model.actuator_ctrlrange[i]).min() * abs(moment[i, j]))
        self._tau_max = tau_max
        self._ctrl_low = np.where(limited, model.actuator_ctrlrange[:, 0], -np.inf)
        self._ctrl_high = np.where(limited, model.actuator_ctrlrange[:, 1], np.inf)

        q, v = pinocchio_state(model, data)
        pin.forwardKinematics(self.pm, self.pd, q)
        pin.updateFramePlacements(self.pm, self.pd)
        self._feet = []
        for foot in robot.feet:
            frame = self.pm.getFrameId(foot.body, pin.FrameType.BODY)
            if frame >= self.pm.nframes:
                raise ValueError(f"{robot.description_path}: no body {foot.body!r} in Pinocchio's "
                                 "model")
            half = 0.5 * np.asarray(foot.sole_size)
            corners = np.array([foot.sole_center + foot.sole_rotation @ np.array([sx * half[0],
                                                                                   sy * half[1],
                                                                                   0.0])
                                for sx in (1, -1) for sy in (1, -1)])
            self._feet.append((frame, corners, self.pd.oMf[frame].copy()))
        self._com_ref = pin.centerOfMass(self.pm, self.pd, q).copy()
        self._q_ref = q.copy()
        self._nf = nf = 3 * 4 * len(self._feet)
        # Each corner's force: mu fz >= |fx|, |fy| (the pyramid), f_min <= fz <= f_max.
        rows, rhs = [], []
        g = self.gains
        for k in range(nf // 3):
            i = nv + 3 * k
            for tangent in (0, 1):
                for sign in (1.0, -1.0):
                    row = np.zeros(nv + nf)
                    row[i + 2], row[i + tangent] = g.friction, -sign
                    rows.append(row)
                    rhs.append(0.0)
            row = np.zeros(nv + nf)
            row[i + 2] = 1.0
            rows += [row, -row]
            rhs += [g.f_min, -g.f_max]
        self._A_force, self._b_force = np.array(rows), np.array(rhs)
        self._bounded = np.isfinite(self._tau_max)
        # The last tick's planned forces at the soles' corners (N, world axes), foot by foot,
        # corner by corner.
        self.forces = np.zeros(nf)

    def step(self) -> None:
        """One control tick: reads ``data``, writes ``data.ctrl``."""
        pin, g = self._pin, self.gains
        pm, pd = self.pm, self.pd
        model, data = self.model, self.data
        nv, nf = model.nv, self._nf
        q, v = pinocchio_state(model, data)
        pin.computeAllTerms(pm, pd, q, v)  # M, h, Jacobians, CoM and its Jacobian
        M = pd.M.copy()
        M = np.triu(M) + np.triu(M, 1).T
        h = pd.nle.copy()
        # Drifts (the accelerations at zero joint acceleration).
        pin.forwardKinematics(pm, pd, q, v, np.zeros(nv))
        pin.updateFramePlacements(pm, pd)
        J_com = pin.jacobianCenterOfMass(pm, pd, q, False)
        pin.centerOfMass(pm, pd, q, v, np.zeros(nv))
        com, com_vel, com_drift = pd.com[0].copy(), pd.vcom[0].copy(), pd.acom[0].copy()

        rows_eq, rhs_eq = [], []
        contact_J = []  # the corners' translational Jacobians, world axes
        world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        for frame, corners, reference in self._feet:
            J = pin.getFrameJacobian(pm, pd, frame, world)
            a0 = pin.getFrameClassicalAcceleration(pm, pd, frame, world).vector
            placement = pd.oMf[frame]
            twist = pin.getFrameVelocity(pm, pd, frame, world).vector
            error = pin.log6(reference.inverse() * placement).vector  # in the foot frame
            error = np.concatenate([placement.rotation @ error[:3], placement.rotation @ error[3:]])
            a_des = -g.kp_contact * error - 2 * np.sqrt(g.kp_contact) * twist
            row = np.zeros((6, nv + nf))
            row[:, :nv] = J
            rows_eq.append(row)
            rhs_eq.append(a_des - a0)
            R = placement.rotation
            for c in corners:
                r = R @ c
                Jp = J[:3] - pin.skew(r) @ J[3:]
                contact_J.append(Jp)
        Jc = np.vstack(contact_J)  # (nf, nv)
        # The floating base's dynamics: M_u qdd + h_u = Jc_u^T f.
        row = np.zeros((6, nv + nf))
        row[:, :nv] = M[:6]
        row[:, nv:] = -Jc[:, :6].T
        rows_eq.insert(0, row)
        rhs_eq.insert(0, -h[:6])
        A_eq, b_eq = np.vstack(rows_eq), np.concatenate(rhs_eq)

        # Costs: 0.5 x^T H x - c^T x.
        H = g.regularisation * np.eye(nv + nf)
        c = np.zeros(nv + nf)
        kd_com = 2 * np.sqrt(g.kp_com)
        a_com = g.kp_com * (self._com_ref - com) - kd_com * com_vel - com_drift
        H[:nv, :nv] += g.w_com * J_com.T @ J_com
        c[:nv] += g.w_com * J_com.T @ a_com
        joint_error = pin.difference(pm, q, self._q_ref)[6:]
        a_posture = g.kp_posture * joint_error - 2 * np.sqrt(g.kp_posture) * v[6:]
        H[6:nv, 6:nv] += g.w_posture * np.eye(nv - 6)
        c[6:nv] += g.w_posture * a_posture
        H[nv:, nv:] += g.w_force_ref * np.eye(nf)

        # Inequalities A x >= b: friction pyramids and normal force bounds (fixed), and
        # tau = M_a qdd + h_a - Jc_a^T f within +/- tau_max.
        T = np.hstack([M[6:], -Jc[:, 6:].T])
        bounded = self._bounded
        A_in = np.vstack([self._A_force, -T[bounded], T[bounded]])
        b_in = np.concatenate([self._b_force, h[6:][bounded] - self._tau_max[bounded],
                               -self._tau_max[bounded] - h[6:][bounded]])

        C = np.vstack([A_eq, A_in]).T
        b = np.concatenate([b_eq, b_in])
        try:
            x = self._quadprog.solve_qp(H, c, C, b, A_eq.shape[0])[0]
        except ValueError:
            # No solution within the bounds (a robot falling): hold the posture task alone.
            x = np.zeros(nv + nf)
            x[6:nv] = a_posture
        self.forces = x[nv:]
        tau = T @ x + h[6:]
        tau -= data.qfrc_passive[6:]  # MuJoCo adds its springs and damping; TSID's model has none
        data.ctrl[:] = np.clip(self._to_ctrl @ tau, self._ctrl_low, self._ctrl_high)


def tsid_balance(model: mujoco.MjModel, data: mujoco.MjData, robot: Any):
    """``TaskSpaceInverseDynamics`` with TSID's gains, as ``sweep_controller`` takes it."""
    return TaskSpaceInverseDynamics(model, data, robot).step

"""How far each leg reaches sideways, the pelvis held as it stands.

For each leg, the farthest its sole centre gets across the other foot (a
crossover: the paper's step for a sideways push swings the foot farther from
the target, which then crosses in front of or behind the support leg) and
outward (a side step), measured from the other sole's centre along the
stance's lateral axis. The pelvis and the other leg keep the standing pose; the
sole stays within 2 cm of its standing height and 0.15 rad of flat; each joint
stays in its MJCF range. A walk by damped least squares from the standing pose
and a random search over the leg's joints, then hill-climbing from the best
poses they found: a bound from below on the true reach, the same for the same
--seed (about 20 s a robot).

A leg whose sole cannot reach across the other foot's centre crosses over only
by rolling the pelvis toward the push and tilting the body with it.

    python examples/sole_reach.py models/unitree_g1.yaml models/humanoid56.yaml
"""

from __future__ import annotations

import argparse
import math

import mujoco
import numpy as np

import mstep


def leg_joints(model: mujoco.MjModel, foot_body: int, pelvis: int) -> list[int]:
    """Hinge and ball joints from the foot body up to the pelvis."""
    joints, b = [], foot_body
    while b not in (pelvis, 0):
        start = model.body_jntadr[b]
        for j in range(start, start + model.body_jntnum[b]):
            if int(model.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE),
                                          int(mujoco.mjtJoint.mjJNT_BALL)):
                joints.append(j)
        b = model.body_parentid[b]
    return joints


def sole_reach(robot: mstep.Robot, samples: int = 20000, climbs: int = 5, iterations: int = 2000,
               seed: int = 0) -> dict:
    """Reach of each sole from the other's centre (m): 'across' and 'outward' per side."""
    rng = np.random.default_rng(seed)
    model = robot.make_model()
    data = mujoco.MjData(model)
    q0 = np.array(robot.default_qpos)
    pelvis = model.body(robot.pelvis).id
    bodies = [model.body(f.body).id for f in robot.feet]

    def sole(i: int) -> tuple[np.ndarray, np.ndarray]:
        f, b = robot.feet[i], bodies[i]
        rot = data.xmat[b].reshape(3, 3)
        return data.xpos[b] + rot @ f.sole_center, rot @ f.sole_rotation

    data.qpos[:] = q0
    mujoco.mj_kinematics(model, data)
    standing = [sole(0), sole(1)]
    result = {"stance_width": float(abs(standing[0][0][1] - standing[1][0][1]))}
    for i, side in enumerate(("left", "right")):
        other = standing[1 - i][0]
        z0 = standing[i][0][2]
        # The lateral axis toward the other foot.
        toward = np.sign(other[1] - standing[i][0][1])
        joints = leg_joints(model, bodies[i], pelvis)
        lo, hi, kinds = [], [], []
        for j in joints:
            a, b = model.jnt_range[j]
            if int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_HINGE):
                lo.append(a), hi.append(b), kinds.append((j, 1, 0.0))
            else:  # a ball: a rotation vector within its cone
                cone = b if b > 0 else math.pi
                lo += [-cone] * 3
                hi += [cone] * 3
                kinds.append((j, 3, cone))
        lo, hi = np.array(lo), np.array(hi)
        # The standing pose: its hinges' angles, no turn of its balls.
        stand = np.concatenate([[q0[model.jnt_qposadr[j]]] if n == 1 else np.zeros(3)
                                for j, n, _ in kinds])

        def evaluate(x: np.ndarray) -> float | None:
            data.qpos[:] = q0
            k = 0
            for j, n, cone in kinds:
                adr = model.jnt_qposadr[j]
                if n == 1:
                    data.qpos[adr] = x[k]
                else:
                    v = x[k:k + 3]
                    angle = float(np.linalg.norm(v))
                    if angle > cone:
                        v, angle = v * cone / angle, cone
                    turn = np.zeros(4)
                    mujoco.mju_axisAngle2Quat(turn, v / angle if angle > 1e-12 else [1, 0, 0],
                                              angle)
                    quat = np.zeros(4)
                    mujoco.mju_mulQuat(quat, q0[adr:adr + 4], turn)
                    data.qpos[adr:adr + 4] = quat
                k += n
            mujoco.mj_kinematics(model, data)
            p, rot = sole(i)
            if abs(p[2] - z0) > 0.02 or rot[2, 2] < math.cos(0.15):
                return None
            return float(p[1] - other[1]) * toward  # > 0: across the other sole's centre

        dofs = [model.jnt_dofadr[j] + d for j, n, _ in kinds for d in range(n)]

        def clamp(q: np.ndarray) -> np.ndarray:
            """q's leg joints back in their ranges; the search's coordinates of q."""
            x = []
            for j, n, cone in kinds:
                adr = model.jnt_qposadr[j]
                if n == 1:
                    q[adr] = np.clip(q[adr], *model.jnt_range[j])
                    x.append([q[adr]])
                    continue
                inv, rel, v = np.zeros(4), np.zeros(4), np.zeros(3)
                mujoco.mju_negQuat(inv, q0[adr:adr + 4])
                mujoco.mju_mulQuat(rel, inv, q[adr:adr + 4])
                mujoco.mju_quat2Vel(v, rel, 1.0)
                angle = float(np.linalg.norm(v))
                if angle > cone:
                    v *= cone / angle
                    turn = np.zeros(4)
                    mujoco.mju_axisAngle2Quat(turn, v / cone, cone)
                    mujoco.mju_mulQuat(q[adr:adr + 4], q0[adr:adr + 4], turn)
                x.append(v)
            return np.concatenate(x)

        def walk(sign: float) -> np.ndarray:
            """Damped least squares from the standing pose: the sole's height
            and tilt held, its lateral position moved 5 mm at a time, until the
            leg cannot follow. The last pose it held."""
            q = q0.copy()
            jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
            goal = standing[i][0][1]
            held = clamp(q.copy())
            for _ in range(200):
                goal += sign * toward * 0.005
                for _ in range(50):
                    data.qpos[:] = q
                    mujoco.mj_kinematics(model, data)
                    mujoco.mj_comPos(model, data)
                    p, rot = sole(i)
                    n = rot[:, 2]
                    err = np.array([p[1] - goal, p[2] - z0, n[0], n[1]])
                    if np.abs(err).max() < 1e-4:
                        break
                    mujoco.mj_jac(model, data, jacp, jacr, p, bodies[i])
                    J = np.vstack([jacp[1:3, dofs], np.cross(jacr[:, dofs].T, n).T[0:2]])
                    v = np.zeros(model.nv)
                    v[dofs] = J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(4), -err)
                    mujoco.mj_integratePos(model, q, v, 1.0)
                    clamp(q)
                if np.abs(err).max() > 1e-3:
                    break
                held = clamp(q.copy())
            return held

        for name, sign in (("across", 1.0), ("outward", -1.0)):
            found = []
            seed_pose = np.clip(walk(sign), lo, hi)
            y = evaluate(seed_pose)
            if y is not None:
                found.append((sign * y, seed_pose))
            poses = np.vstack([stand, lo + (hi - lo) * rng.random((samples, len(lo)))])
            for x in poses:
                y = evaluate(x)
                if y is not None:
                    found.append((sign * y, x))
            found.sort(key=lambda c: -c[0])
            best = found[0][0]
            for value, x in found[:climbs]:
                step = 0.2
                for _ in range(iterations):
                    trial = np.clip(x + rng.normal(scale=step, size=x.shape), lo, hi)
                    y = evaluate(trial)
                    if y is not None and sign * y > value:
                        value, x = sign * y, trial
                    step = max(0.005, step * 0.995)
                best = max(best, value)
            # across: past the other sole's centre; outward: the soles' distance.
            result[f"{side}_{name}"] = float(best)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", default=[None], help="robot description YAMLs")
    parser.add_argument("--samples", type=int, default=20000, help="random poses per search")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print("| robot | stance width | across the other sole's centre (left, right) | "
          "outward, the soles apart (left, right) |")
    print("|---|---|---|---|")
    for path in args.robots:
        robot = mstep.load_robot(path)
        r = sole_reach(robot, samples=args.samples, seed=args.seed)
        w = r["stance_width"]
        print(f"| {path or 'humanoid56'} | {w:.3f} m | {r['left_across']:+.3f} m, "
              f"{r['right_across']:+.3f} m ({r['left_across'] / w:+.2f}, "
              f"{r['right_across'] / w:+.2f} stance widths) | {r['left_outward']:.3f} m, "
              f"{r['right_outward']:.3f} m |")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""A controller of your own, pushed and judged as mstep's: here joint PD to the standing pose.

Each push runs your controller in a MuJoCo loop under `mstep.Referee`, which applies the push,
watches for a fall and judges the end as mstep judges its own runs (on both feet, at rest and
upright). `mstep.sweep_controller` does that for every heading x force x start time, on all
cores, and `mstep.sweep` sweeps mstep's controller over the same pushes:

    examples/compare_my_controller.py --headings 0:315:45 --forces 10:200:10 --out compare.png

Two baselines come with it (`--baseline`):
- `joint-pd`: what a robot of stiff position servos does: each actuated joint held to the
  standing pose by PD, plus MuJoCo's bias forces (gravity and Coriolis, as computed for the
  floating body), with no notion of balance;
- `tsid`: TSID's balance QP (`mstep.baselines`, the `baselines` extra), the whole-body
  inverse dynamics most balance controllers are built on; it never steps.
Replace them with yours: a function of (model, data, robot) that returns the step writing
data.ctrl.
"""

from __future__ import annotations

import argparse
import sys

import mujoco
import numpy as np

import mstep
from mstep.baselines import actuator_moments  # needs no more than mstep itself


def joint_pd(model: mujoco.MjModel, data: mujoco.MjData, robot: mstep.Robot, kp: float = 800.0,
             kd: float = 40.0):
    """Joint PD (N m/rad, N m s/rad) to the standing pose, plus the bias forces."""
    q0 = robot.default_qpos.copy()
    to_ctrl = np.linalg.pinv(actuator_moments(model, data).T)  # joint torques to ctrl
    error = np.zeros(model.nv)
    limited = model.actuator_ctrllimited.astype(bool)
    low = np.where(limited, model.actuator_ctrlrange[:, 0], -np.inf)
    high = np.where(limited, model.actuator_ctrlrange[:, 1], np.inf)

    def step() -> None:
        mujoco.mj_differentiatePos(model, error, 1.0, data.qpos, q0)
        tau = kp * error - kd * data.qvel + data.qfrc_bias
        tau[:6] = 0.0  # the free joint has no motor
        data.ctrl[:] = np.clip(to_ctrl @ tau, low, high)

    return step


def tsid(model: mujoco.MjModel, data: mujoco.MjData, robot: mstep.Robot):
    """TSID's balance QP, with the gains mstep.baselines.TsidGains defaults to."""
    from mstep.baselines import TaskSpaceInverseDynamics

    return TaskSpaceInverseDynamics(model, data, robot).step


BASELINES = {"joint-pd": (joint_pd, "joint PD"), "tsid": (tsid, "TSID QP")}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default=None, help="robot description (default humanoid56)")
    parser.add_argument("--baseline", choices=sorted(BASELINES), default="joint-pd")
    parser.add_argument("--headings", default="0:315:45", help="deg, FROM:TO:STEP or A,B,C")
    parser.add_argument("--forces", default="10:200:10", help="N")
    parser.add_argument("--times", default="1.0,1.17,1.27", help="push start times (s)")
    parser.add_argument("--duration", type=float, default=0.5, help="push duration (s)")
    parser.add_argument("--sim-time", type=float, default=8.0, help="simulated per push (s)")
    parser.add_argument("--workers", type=int, default=None, help="processes (default: cores)")
    parser.add_argument("--ray", action="store_true",
                        help="the pushes as tasks on a Ray cluster (RAY_ADDRESS, else a local one)")
    parser.add_argument("--out", default=None, help="polar plot of the three envelopes (PNG)")
    args = parser.parse_args(argv)
    try:
        grid = dict(headings=args.headings, forces=args.forces, start_times=args.times,
                    durations=args.duration, sim_time=args.sim_time, robot=args.robot,
                    workers=args.workers, backend="ray" if args.ray else "threads")
        make, label = BASELINES[args.baseline]
        mine = mstep.sweep_controller(make, **grid)
        ours = mstep.sweep(**grid)
    except (ValueError, FileNotFoundError, TypeError, ImportError, ConnectionError) as e:
        print(f"compare_my_controller: {e}", file=sys.stderr)
        return 2

    def n(x: float) -> str:
        return "-" if np.isnan(x) else f"{x:g} N"

    print(f"{'heading':>8} {label:>10} {'mstep, standing':>16} {'mstep, stepping':>16}")
    for h, a, b, c in zip(mine.headings, mine.stepping_limit, ours.postural_limit,
                          ours.stepping_limit):
        print(f"{h:8g} {n(a):>10} {n(b):>16} {n(c):>16}")
    recovered = int(mine.runs["recovered"].sum())
    print(f"recovered: {label} {recovered}, mstep standing "
          f"{int(ours.runs['recovered'][ours.runs['stepping'] == 0].sum())}, mstep stepping "
          f"{int(ours.runs['recovered'][ours.runs['stepping'] == 1].sum())} "
          f"of {len(mine.runs['force'])} pushes each")
    if args.out:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        theta = np.radians(np.append(mine.headings, mine.headings[0]))
        ax = plt.figure(figsize=(6, 6)).add_subplot(projection="polar")
        ax.set_theta_zero_location("N")  # as mstep's envelope.png: 0° forward up, 90° left
        for limits, name in ((mine.stepping_limit, label),
                             (ours.postural_limit, "mstep, standing"),
                             (ours.stepping_limit, "mstep, stepping")):
            r = np.nan_to_num(np.append(limits, limits[0]))
            ax.plot(theta, r, marker="o", label=name)
        ax.set_title("largest push recovered (N), by heading (0: forward, 90: left)")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3)
        plt.savefig(args.out, dpi=100, bbox_inches="tight")
        print(f"plot: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""mstep's controller in your own MuJoCo loop.

Loads the robot's model as a ``mujoco.MjModel`` (``load_robot(...).make_model()``, the
model as mstep runs it: a Menagerie robot's servos turned into motors, say), lets mstep.Controller write
``data.ctrl`` each step, pushes the trunk from the side half-way, and plots
the CoM and the stepping phases with matplotlib. Where a display exists, the
run is shown in ``mujoco.viewer`` as it goes (``--no-viewer`` to skip it).

    python examples/push_in_my_loop.py                 # 100 N from the left
    python examples/push_in_my_loop.py --force 150 --heading 180 --out my_push.png
    python examples/push_in_my_loop.py --robot models/unitree_g1.yaml --force 60 --heading 0
"""

from __future__ import annotations

import argparse
import os
import sys

import matplotlib

if not os.environ.get("DISPLAY"):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt
import mujoco
import numpy as np

import mstep


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--force", type=float, default=100.0, help="push force (N)")
    parser.add_argument("--duration", type=float, default=0.5, help="push duration (s)")
    parser.add_argument("--heading", type=float, default=90.0, help="0 forward, 90 left (deg)")
    parser.add_argument("--sim-time", type=float, default=5.0, help="simulated time (s)")
    parser.add_argument("--robot", default=None, help="robot description YAML")
    parser.add_argument("--out", default="push_in_my_loop.png", help="figure to write")
    parser.add_argument("--no-viewer", action="store_true", help="never open mujoco.viewer")
    args = parser.parse_args()
    start = 1.0  # the push's start (s)
    if args.force < 0 or args.duration <= 0 or args.sim_time <= start:
        parser.error(f"--force must be 0 or more (N), --duration more than 0 and --sim-time more "
                     f"than the push's start, {start:g} s")

    try:
        # Your model and data, from the robot's model as mstep loads it (for a
        # Menagerie robot, its servos turned into motors).
        robot = mstep.load_robot(args.robot)
        model = robot.make_model()
        data = mujoco.MjData(model)
        controller = mstep.Controller(model, data, robot=args.robot)
    except (ValueError, FileNotFoundError) as e:
        print(f"push_in_my_loop: {e}", file=sys.stderr)  # one line, as mstep's own
        sys.exit(2)
    controller.reset()  # the standing pose

    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.trunk)
    heading = np.deg2rad(args.heading)
    push = args.force * np.array([np.cos(heading), np.sin(heading), 0.0])

    times, com, phases = [], [], []

    def physics_step() -> None:
        # Your own push: a force at the trunk's CoM for the push's duration.
        pushing = start <= data.time < start + args.duration
        data.xfrc_applied[trunk, :3] = push if pushing else 0.0
        controller.step()  # reads data, writes data.ctrl
        mujoco.mj_step(model, data)
        times.append(data.time)
        com.append(data.subtree_com[1].copy())
        phases.append(controller.telemetry.phase)

    viewer = None
    if os.environ.get("DISPLAY") and not args.no_viewer:
        from mujoco import viewer as mujoco_viewer

        viewer = mujoco_viewer.launch_passive(model, data)
    while data.time < args.sim_time and not (viewer and not viewer.is_running()):
        physics_step()
        if viewer:
            viewer.sync()
    if viewer:
        viewer.close()

    summary = controller.summary()
    outcome = "fell" if summary.fell else ("recovered" if summary.recovered else "standing")
    steps = ", ".join(f"{s.foot} {s.length:.2f} m" for s in summary.steps)
    print(f"{args.force:.0f} N x {args.duration} s at {args.heading:.0f} deg: {outcome}, "
          f"{len(summary.steps)} step(s)" + (f": {steps}" if steps else ""))

    com = np.array(com)
    fig, (top, side) = plt.subplots(1, 2, figsize=(10, 4))
    top.plot(com[:, 0], com[:, 1], label="CoM")
    for s in summary.steps:
        top.plot(*s.land_pos, "o", label=f"{s.foot} foot lands")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_aspect("equal", adjustable="datalim")
    top.legend(fontsize=8)
    side.plot(times, com[:, 2], label="CoM height")
    stepping = np.array([p != "balance" for p in phases])
    side.fill_between(times, com[:, 2].min(), com[:, 2].max(), where=stepping, alpha=0.2,
                      label="stepping")
    side.axvspan(start, start + args.duration, color="red", alpha=0.1, label="push")
    side.set_xlabel("time (s)")
    side.set_ylabel("z (m)")
    side.legend(fontsize=8)
    fig.suptitle(f"{args.force:.0f} N for {args.duration} s from {args.heading:.0f} deg: {outcome}")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"figure in {args.out}")


if __name__ == "__main__":
    main()

"""How far each leg reaches sideways, the pelvis held as it stands, as a table.

For each robot, each sole's farthest reach across the other foot (past the
other sole's centre: the paper's step for a sideways push swings the foot
farther from the target, which then crosses in front of or behind the support
leg) and outward (a side step), from ``Robot.sole_reach`` (the figures
``mstep check`` prints). A leg whose sole cannot get past the other sole's
centre crosses over only by rolling the pelvis toward the push and tipping the
body with it.

    python examples/sole_reach.py models/unitree_g1.yaml models/humanoid56.yaml
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import mstep


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", default=[None], help="robot description YAMLs")
    parser.add_argument("--samples", type=int, default=20000, help="random poses per search")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.samples < 1:
        parser.error("--samples must be 1 or more")
    rows = []
    for path in args.robots:
        try:
            robot = mstep.load_robot(path)
            reach = robot.sole_reach(samples=args.samples, seed=args.seed)
        except (ValueError, FileNotFoundError) as e:
            print(f"sole_reach: {e}", file=sys.stderr)  # one line, as mstep's own
            sys.exit(2)
        left, right = reach["left"], reach["right"]
        w = float(np.linalg.norm(robot.default_stance))
        rows.append(f"| {path or 'humanoid56'} | {w:.3f} m | {left['across']:+.3f} m, "
                    f"{right['across']:+.3f} m ({left['across'] / w:+.2f}, "
                    f"{right['across'] / w:+.2f} stance widths) | {left['outward']:.3f} m, "
                    f"{right['outward']:.3f} m |")
    print("| robot | stance width | across the other sole's centre (left, right) | "
          "outward, the soles apart (left, right) |")
    print("|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    main()

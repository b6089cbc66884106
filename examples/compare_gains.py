"""Where a robot survives, with its gains and with one changed: two envelopes on one polar plot.

Sweeps 0.5 s pushes at the trunk over headings, forces and start times twice, with stepping:
once as shipped and once with the gains given by --set (dotted keys of the gains file, set
over the robot's own gains, as ``mstep sweep --set``). Prints, per heading, the largest force
recovered with every weaker one at every start time, and draws both with matplotlib.

    python examples/compare_gains.py --set stepping.leg_use=0.95
    python examples/compare_gains.py --robot models/unitree_g1.yaml --forces 20:120:10 \\
        --set stepping.landing_depth=0.094 --out g1_landing_depth.png
"""

from __future__ import annotations

import argparse
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import mstep


def parse_setting(text: str) -> tuple[str, object]:
    key, sep, value = text.partition("=")
    if not sep or not key or not value:
        raise argparse.ArgumentTypeError(f"--set: expected KEY=VALUE, got {text!r}")
    try:
        return key, json.loads(value)  # numbers, true/false, [a, b, c]
    except ValueError:
        return key, value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default=None, help="robot description YAML")
    parser.add_argument("--set", dest="settings", type=parse_setting, action="append",
                        required=True, help="a changed gain, KEY=VALUE (repeatable)")
    parser.add_argument("--headings", default="0:315:45", help="deg: FROM:TO:STEP or A,B,...")
    parser.add_argument("--forces", default="40:200:10", help="N: FROM:TO:STEP")
    parser.add_argument("--times", default="1.0,1.17,1.27", help="push start times (s)")
    parser.add_argument("--sim-time", type=float, default=8.0, help="simulated time a push (s)")
    parser.add_argument("--workers", type=int, default=None, help="pushes at once (default: cores)")
    parser.add_argument("--ray", action="store_true",
                        help="the pushes as tasks on a Ray cluster (RAY_ADDRESS, else a local one)")
    parser.add_argument("--out", default="compare_gains.png", help="figure to write")
    args = parser.parse_args()

    gains = dict(args.settings)
    common = dict(start_times=args.times, stepping=True, sim_time=args.sim_time,
                  robot=args.robot, workers=args.workers,
                  backend="ray" if args.ray else "threads")
    try:
        shipped = mstep.sweep(args.headings, args.forces, **common)
        changed = mstep.sweep(args.headings, args.forces, gains=gains, **common)
    except (ValueError, FileNotFoundError, TypeError, ImportError, ConnectionError) as e:
        print(f"compare_gains: error: {e}", file=sys.stderr)  # one line, as mstep's own
        sys.exit(2)

    label = ", ".join(f"{k}={v}" for k, v in gains.items())
    print(f"{'heading':>8} {'shipped':>8} {'changed':>8}   (N; changed: {label})")
    def newtons(limit: float) -> str:
        return f"{limit:8.0f}" if np.isfinite(limit) else "    none"  # not even the weakest

    for h, a, b in zip(shipped.headings, shipped.stepping_limit, changed.stepping_limit):
        print(f"{h:8.1f} {newtons(a)} {newtons(b)}")
    for name, e in (("shipped", shipped), ("changed", changed)):
        recovered = int(np.sum(e.runs["recovered"]))
        print(f"{name}: {recovered} of {len(e.runs['recovered'])} pushes recovered")

    ax = plt.figure(figsize=(5, 5)).add_subplot(projection="polar")
    ax.set_theta_zero_location("N")  # as mstep's envelope.png: 0° forward up, 90° left
    for name, e in (("shipped", shipped), (label, changed)):
        theta = np.deg2rad(np.append(e.headings, e.headings[0]))
        limit = np.nan_to_num(np.append(e.stepping_limit, e.stepping_limit[0]))
        ax.plot(theta, limit, marker="o", label=name)
    ax.set_title("largest force recovered (N), 0° forward, 90° left")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2, fontsize="small")
    plt.savefig(args.out, dpi=120, bbox_inches="tight")
    print(f"figure in {args.out}")


if __name__ == "__main__":
    main()

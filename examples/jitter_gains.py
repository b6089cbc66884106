"""How much of the envelope is the controller, and how much the tuning?

Every number in the gains file is scaled by its own random factor in
[1 - s, 1 + s] (zeros stay zero, switches and names are kept), and the same
pushes are run with each draw. A controller whose recoveries come from its
structure keeps most of them; one whose recoveries come from a lucky choice of
digits loses them.

    python examples/jitter_gains.py                     # 10 draws of ±5 %
    python examples/jitter_gains.py --draws 20 --scale 0.1 --forces 80,100,120
    python examples/jitter_gains.py --draws 50 --ray    # on a Ray cluster (RAY_ADDRESS)

Prints, for each draw, how many of the pushes the defaults recover it still
recovers, and the share over all draws. The draws come from --seed: the same
seed gives the same draws and the same results.
"""
from __future__ import annotations

import argparse
import random
import sys

import mstep


def numeric_leaves(yaml_text: str) -> dict[str, list[float] | float]:
    """The numbers of a gains file as ``mstep.ControllerConfig.to_yaml`` writes it
    (nested mappings by indentation, scalars and flow lists), by dotted key."""
    out: dict[str, list[float] | float] = {}
    path: list[tuple[int, str]] = []
    for line in yaml_text.splitlines():
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        key, _, value = line.strip().partition(":")
        while path and path[-1][0] >= indent:
            path.pop()
        value = value.strip()
        if not value:
            path.append((indent, key))
            continue
        dotted = ".".join([p for _, p in path] + [key])
        if value.startswith("["):
            try:
                out[dotted] = [float(v) for v in value.strip("[]").split(",")]
            except ValueError:
                pass
            continue
        if value in ("true", "false"):
            continue
        try:
            out[dotted] = float(value)
        except ValueError:
            pass
    return out


def jittered(values: dict[str, list[float] | float], scale: float,
             rng: random.Random) -> dict[str, list[float] | float]:
    def one(v: float) -> float:
        return v * (1.0 + rng.uniform(-scale, scale))

    return {k: [one(x) for x in v] if isinstance(v, list) else one(v)
            for k, v in values.items()}


def recovered(envelope: mstep.Envelope) -> set[tuple[float, float, float, float]]:
    r = envelope.runs
    return {(h, f, t, d) for h, f, t, d, ok in zip(r["heading_deg"], r["force"],
                                                     r["start_time"], r["duration"],
                                                     r["recovered"]) if ok}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--draws", type=int, default=10)
    p.add_argument("--scale", type=float, default=0.05, help="±share of each gain (0.05: ±5 %%)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--headings", default="0:330:30")
    p.add_argument("--forces", default="80,100")
    p.add_argument("--times", default="1.0")
    p.add_argument("--durations", default="0.5")
    p.add_argument("--controller", default=None, help="gains file (default: the shipped one)")
    p.add_argument("--robot", default=None)
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--ray", action="store_true",
                   help="the pushes as tasks on a Ray cluster (RAY_ADDRESS, else a local one)")
    args = p.parse_args(argv)
    if args.draws < 1 or not 0 <= args.scale < 1:
        p.error("--draws must be at least 1 and --scale in [0, 1)")

    try:
        base = mstep.load_config(args.controller)
    except (ValueError, FileNotFoundError) as e:
        print(f"jitter_gains: {e}", file=sys.stderr)  # one line, as mstep's own
        return 2
    values = numeric_leaves(base.to_yaml())
    # A value at the end of its range (a share of 1 that means "off", say) is
    # a switch, not a gain: it is left as it is.
    for key in list(values):
        for sign in (-1, 1):
            v = values[key]
            edge = [x * (1 + sign * args.scale) for x in v] if isinstance(v, list) else \
                v * (1 + sign * args.scale)
            try:
                base.with_values({key: edge})
            except ValueError:
                print(f"{key}: kept at {v} (±{args.scale:.0%} leaves its range)")
                del values[key]
                break
    # Each draw's gains go with its pushes by value (``gains``), not as a file,
    # so that a cluster's nodes need no file of this machine's.
    pushes = dict(headings=args.headings, forces=args.forces, start_times=args.times,
                  durations=args.durations, stepping=True, robot=args.robot,
                  controller=args.controller, workers=args.workers,
                  backend="ray" if args.ray else "threads")
    try:
        reference = recovered(mstep.sweep(**pushes))
        print(f"defaults: {len(reference)} pushes recovered; {len(values)} gains, "
              f"each scaled by up to ±{args.scale:.0%}")
        if not reference:
            print("the defaults recover none of these pushes: nothing to compare", file=sys.stderr)
            return 1
        rng = random.Random(args.seed)
        kept_total = 0
        for draw in range(args.draws):
            got = recovered(mstep.sweep(gains=jittered(values, args.scale, rng), **pushes))
            kept = len(got & reference)
            kept_total += kept
            print(f"draw {draw + 1}: {kept} of {len(reference)} kept ({kept / len(reference):.0%}), "
                  f"{len(got - reference)} others recovered")
    except (ValueError, FileNotFoundError, ImportError, ConnectionError) as e:
        print(f"jitter_gains: {e}", file=sys.stderr)  # one line, as mstep's own
        return 2
    share = kept_total / (args.draws * len(reference))
    print(f"jitter: draws={args.draws} scale={args.scale} kept_share={share:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

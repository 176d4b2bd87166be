#!/usr/bin/env python3
"""Chooses the obstacle layout of the shipped paper scenario, from case 1 (no saturation) alone.

The paper gives no obstacle layout. This script draws seeded candidate layouts of vertical
cylinders (pillars) near the route that case 1 flies without obstacles, flies case 1 through
each with the awquad binary, and keeps the layouts that case 1 must steer around:
  - case 1 arrives (so no collision, no divergence, no flip);
  - its minimal clearance is at least --min-clearance (it does not graze a pillar);
  - its route bends: some point of it is at least --min-deviation from the obstacle-free route;
  - at least two pillars enter the outer ellipsoid E_o of (48) during the flight (tested with the
    pillar's surface point nearest to the vehicle, expressed in B).
Among those it chooses the layout with the most pillars in E_o, then the largest clearance.
Cases 2 and 3 are never run: nothing is tuned on them (docs/reproduction.md).

  scripts/choose_layout.py build/release/src/awquad/app/awquad scenarios/paper_pillar.toml
Needs numpy. Prints every candidate and the chosen [[obstacles]] block.
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile

import numpy as np

COLUMNS = ("t", "x", "y", "z", "qw", "qx", "qy", "qz")


def scenario_text(base, pillars):
    """The base scenario without its obstacles and cases, with the given pillars and case 1."""
    head = base.split("# Obstacle layout")[0].split("[[obstacles]]")[0]
    head = head.split("[[cases]]")[0]
    if not pillars:
        head = "obstacles = []\n" + head
    body = "".join(
        f'[[obstacles]]\ntype = "cylinder"\ncenter = [{x:.2f}, {y:.2f}, 2.0]\n'
        f"radius = {r:.2f}\nheight = 4.0\n\n" for x, y, r in pillars)
    return head + body + '[[cases]]\nname = "case1_no_saturation"\nsaturation = false\nawc = false\n'


def fly_case1(awquad, base, pillars, work):
    os.makedirs(work, exist_ok=True)
    path = os.path.join(work, "scenario.toml")
    with open(path, "w") as f:
        f.write(scenario_text(base, pillars))
    out = os.path.join(work, "out")
    subprocess.run([awquad, "run", path, "--no-figures", "-q", "--trace-every", "10", "-j", "1",
                    "--out", out], check=True, capture_output=True)
    with open(os.path.join(out, "summary.json")) as f:
        case = json.load(f)["cases"][0]
    trace = os.path.join(out, "case1_no_saturation", "trace.csv")
    with open(trace) as f:
        header = f.readline().strip().split(",")
    cols = [header.index(c) for c in COLUMNS]
    data = np.loadtxt(trace, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
    return case, dict(zip(COLUMNS, data.T))


def R_WB(qw, qx, qy, qz):
    return np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)],
                     [2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)],
                     [2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)]])


def pillars_in_outer(tr, pillars, outer_axes):
    """How many pillars have their nearest surface point inside E_o at some step."""
    count = 0
    for (cx, cy, r) in pillars:
        for k in range(len(tr["t"])):
            p = np.array([tr["x"][k], tr["y"][k], tr["z"][k]])
            d = p[:2] - (cx, cy)
            n = np.linalg.norm(d)
            if n == 0.0:
                continue
            c = np.array([cx + d[0] / n * r, cy + d[1] / n * r, p[2]])  # nearest surface point
            d_B = R_WB(tr["qw"][k], tr["qx"][k], tr["qy"][k], tr["qz"][k]).T @ (c - p)
            if np.sum((d_B / outer_axes) ** 2) <= 1.0:
                count += 1
                break
    return count


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("awquad", help="the awquad binary")
    ap.add_argument("base", help="the scenario whose vehicle, gains, start, goal and gust are used")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--count", type=int, default=60, help="candidate layouts")
    ap.add_argument("--min-clearance", type=float, default=0.4, help="[m]")
    ap.add_argument("--min-deviation", type=float, default=0.5, help="[m]")
    ap.add_argument("--outer-axes", type=float, nargs=3, default=[1.65, 1.12, 0.83],
                    help="semi-axes of E_o [m] (the base scenario's guidance.outer_axes)")
    args = ap.parse_args()
    with open(args.base) as f:
        base = f.read()
    outer = np.array(args.outer_axes)
    rng = random.Random(args.seed)
    with tempfile.TemporaryDirectory(prefix="awquad-layout-") as tmp:
        _, free = fly_case1(args.awquad, base, [], os.path.join(tmp, "free"))
        route = np.stack([free["x"], free["y"]], 1)
        start, goal = route[0], route[-1]
        # Pillars are drawn near the part of the route flown between 1.5 s and 6 s.
        near = route[(free["t"] >= 1.5) & (free["t"] <= 6.0)]
        kept = []
        for i in range(args.count):
            n = rng.choice([3, 4, 5])
            pillars = []
            while len(pillars) < n:
                x, y = near[rng.randrange(len(near))] + (rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8))
                r = rng.uniform(0.2, 0.45)
                if min(np.hypot(*(np.array([x, y]) - start)), np.hypot(*(np.array([x, y]) - goal))) < r + 1.0:
                    continue  # keep the start and the goal free
                if any(math.hypot(x - a, y - b) < r + c + 0.5 for a, b, c in pillars):
                    continue  # a gap of at least 0.5 m between pillars
                pillars.append((round(x, 2), round(y, 2), round(r, 2)))
            case, tr = fly_case1(args.awquad, base, pillars, os.path.join(tmp, f"c{i}"))
            path = np.stack([tr["x"], tr["y"]], 1)
            dev = max(np.min(np.linalg.norm(route - p, axis=1)) for p in path)
            n_in = pillars_in_outer(tr, pillars, outer) if case["outcome"] == "arrived" else 0
            ok = (case["outcome"] == "arrived" and case["min_clearance_m"] >= args.min_clearance
                  and dev >= args.min_deviation and n_in >= 2)
            print(f"{i:3d} {case['outcome']:9s} clearance {case['min_clearance_m']:.3f} m  "
                  f"distance {case['distance_m']:.3f} m  deviation {dev:.2f} m  in E_o {n_in}/{n}"
                  f"{'  kept' if ok else ''}  {pillars}", flush=True)
            if ok:
                kept.append((n_in, case["min_clearance_m"], i, pillars))
    if not kept:
        print("no candidate meets the criteria", file=sys.stderr)
        return 1
    n_in, clear, i, pillars = max(kept, key=lambda k: (k[0], k[1], -k[2]))
    print(f"\nchosen: candidate {i} ({n_in} pillars in E_o, clearance {clear:.3f} m)\n")
    for x, y, r in pillars:
        print(f'[[obstacles]]\ntype = "cylinder"\ncenter = [{x:.2f}, {y:.2f}, 2.0]\n'
              f"radius = {r:.2f}\nheight = 4.0\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

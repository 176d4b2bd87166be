#!/usr/bin/env python3
"""Vehicle-steps per second from Python: awquad.Batch (N vehicles stepped in C++, in parallel,
one call per step) against a round-robin of N awquad.ClosedLoop objects (one Python call per
vehicle and step), at N = 1, 64, 1024 (docs/performance.md, "Many vehicles from Python").

    PYTHONPATH=build/release/python /usr/bin/python3 bench/batch_bench.py [--jobs 2] \
        [--sizes 1,64,1024] [--steps 2000] [--repeats 3]

The scene is scenarios/paper_pillar.toml, case 3 (the scene `awquad bench` measures on), with
the scenario's own guidance and controller ("none") and with thrust_body_rates actions from
Python (a constant hover command: the cost of taking an (N, 4) array every step). Prints a
Markdown table: best of the repeats, wall clock.
"""
import argparse
import os
import time

import numpy as np

import awquad


def scene(steps):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    sc = awquad.Scenario.load(os.path.join(root, "scenarios", "paper_pillar.toml"))
    # Long enough that no vehicle ends inside the measured steps (30 s = 30 000 steps).
    return sc.set("simulation.duration", max(30.0, steps / 1000.0 + 1.0))


def bench_batch(sc, n, steps, jobs, action):
    b = awquad.Batch(sc, n=n, case=3, action=action, jobs=jobs)
    a = None if action == "none" else np.tile([1.01 * 9.81, 0.0, 0.0, 0.0], (n, 1))
    b.step(a)  # first step: observers start
    t0 = time.perf_counter()
    for _ in range(steps):
        b.step(a)
    dt = time.perf_counter() - t0
    assert not b.done.any()
    return n * steps / dt


def bench_round_robin(sc, n, steps):
    sims = [awquad.ClosedLoop(sc, case=3) for _ in range(n)]
    for s in sims:
        s.step()
    t0 = time.perf_counter()
    for _ in range(steps):
        for s in sims:
            s.step()
    dt = time.perf_counter() - t0
    return n * steps / dt


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1,64,1024")
    ap.add_argument("--steps", type=int, default=2000, help="batch steps per measurement")
    ap.add_argument("--rr-vehicle-steps", type=int, default=200_000,
                    help="vehicle-steps per round-robin measurement")
    ap.add_argument("--jobs", type=int, default=0, help="threads of the batch (0: all cores)")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    sizes = [int(s) for s in a.sizes.split(",")]
    sc = scene(a.steps)
    print(f"threads: {a.jobs or os.cpu_count()}, steps per batch measurement: {a.steps}, "
          f"best of {a.repeats}\n")
    print("| N | batch, action none [vehicle-steps/s] | batch, thrust_body_rates | "
          "round-robin ClosedLoop.step() | batch / round-robin |")
    print("|---:|---:|---:|---:|---:|")
    for n in sizes:
        steps = max(10, min(a.steps, 2_000_000 // n)) if n > 64 else a.steps
        none = max(bench_batch(sc, n, steps, a.jobs, "none") for _ in range(a.repeats))
        rates = max(bench_batch(sc, n, steps, a.jobs, "thrust_body_rates") for _ in range(a.repeats))
        rr_steps = max(5, a.rr_vehicle_steps // n)
        rr = max(bench_round_robin(sc, n, rr_steps) for _ in range(a.repeats))
        print(f"| {n} | {none:,.0f} | {rates:,.0f} | {rr:,.0f} | {none / rr:.1f}x |", flush=True)


if __name__ == "__main__":
    main()

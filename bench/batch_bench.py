#!/usr/bin/env python3
"""Vehicle-steps per second from Python: awquad.Batch (N vehicles stepped in C++, in parallel,
one call per step) against a round-robin of N awquad.ClosedLoop objects (one Python call per
vehicle and step), at N = 1, 64, 1024 (docs/performance.md, "Many vehicles from Python").

    PYTHONPATH=build/release/python /usr/bin/python3 bench/batch_bench.py [--jobs 2] \
        [--sizes 1,64,1024] [--steps 2000] [--repeats 3]

The scene is scenarios/paper_pillar.toml, case 3 (the scene `awquad bench` measures on), with
the scenario's own guidance and controller ("none") and with thrust_body_rates actions from
Python (a constant hover command: the cost of taking an (N, 4) array every step). Prints a
Markdown table, best of the repeats: vehicle-steps per wall-clock second, and per CPU second
of the process (all its threads; TBB's idle spinning counted), which a loaded machine changes
much less. On a machine shared with other work only the CPU figure compares.
"""
import argparse
import os
import time

import numpy as np

import awquad


def scene(steps):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    sc = awquad.Scenario.load(os.path.join(root, "scenarios", "paper_pillar.toml"))
    # Long enough that no vehicle ends inside the measured steps (1 kHz control), and the
    # vehicle hovers on at the goal (no stop at arrival): every step is a full step.
    return (sc.set("simulation.duration", max(30.0, steps / 1000.0 + 1.0))
            .set("simulation.stop_at_arrival", False))


def bench_batch(sc, n, steps, jobs, action, block=1):
    b = awquad.Batch(sc, n=n, case=3, action=action, jobs=jobs)
    a = None if action == "none" else np.tile([1.01 * 9.81, 0.0, 0.0, 0.0], (n, 1))
    b.step(a)  # first step: observers start
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps // block):
        b.step(a, steps=block)
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    assert not b.done.any()
    return n * steps / dt, n * steps / dc


def bench_round_robin(sc, n, steps):
    sims = [awquad.ClosedLoop(sc, case=3) for _ in range(n)]
    for s in sims:
        s.step()
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        for s in sims:
            s.step()
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    return n * steps / dt, n * steps / dc


def bench_runs(n, jobs):
    """Whole 30 s runs of the bench scene (stop at arrival as the scene says): the batch's
    run() over n vehicles against one ClosedLoop.step_n(-1) (the C++ loop, one core)."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    sc = awquad.Scenario.load(os.path.join(root, "scenarios", "paper_pillar.toml"))
    b = awquad.Batch(sc, n=n, case=3, jobs=jobs, seed=1)
    t0, c0 = time.perf_counter(), time.process_time()
    b.run()
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    steps = int(b.steps_taken.sum())
    one = awquad.ClosedLoop(sc, case=3)
    t1, c1 = time.perf_counter(), time.process_time()
    k = one.step_n(-1)
    dt1, dc1 = time.perf_counter() - t1, time.process_time() - c1
    return (steps / dt, steps / dc), (k / dt1, k / dc1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1,64,1024")
    ap.add_argument("--steps", type=int, default=2000, help="batch steps per measurement")
    ap.add_argument("--jobs", type=int, default=0, help="threads of the batch (0: all cores)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--runs-n", type=int, default=1024, help="vehicles of the whole-run measurement (0: none)")
    a = ap.parse_args()
    sizes = [int(s) for s in a.sizes.split(",")]
    sc = scene(a.steps)
    print(f"threads: {a.jobs or os.cpu_count()}, steps per batch measurement: {a.steps}, "
          f"best of {a.repeats}\n")
    print("| N | batch, action none [vehicle-steps/s wall; per CPU s] | batch, thrust_body_rates | "
          "batch, none, step(steps=100) | round-robin ClosedLoop.step() | batch / round-robin "
          "(wall; CPU) |")
    print("|---:|---:|---:|---:|---:|---:|")
    best = lambda runs: tuple(max(r[i] for r in runs) for i in range(2))  # noqa: E731
    fmt = lambda r: f"{r[0]:,.0f}; {r[1]:,.0f}"  # noqa: E731
    for n in sizes:
        steps = max(10, min(a.steps, 2_000_000 // n)) if n > 64 else a.steps
        none = best([bench_batch(sc, n, steps, a.jobs, "none") for _ in range(a.repeats)])
        rates = best([bench_batch(sc, n, steps, a.jobs, "thrust_body_rates") for _ in range(a.repeats)])
        blocked = best([bench_batch(sc, n, max(100, steps), a.jobs, "none", 100)
                        for _ in range(a.repeats)])
        rr_steps = steps  # the same control steps (the same phase of the flight) as the batch
        rr = best([bench_round_robin(sc, n, rr_steps) for _ in range(a.repeats)])
        print(f"| {n} | {fmt(none)} | {fmt(rates)} | {fmt(blocked)} | {fmt(rr)} | "
              f"{none[0] / rr[0]:.1f}x; {none[1] / rr[1]:.1f}x |", flush=True)
    if a.runs_n > 0:
        batch, one = bench_runs(a.runs_n, a.jobs)
        print(f"\nWhole 30 s runs, case 3: Batch(n={a.runs_n}).run() {fmt(batch)} vehicle-steps/s "
              f"(wall; per CPU s); one ClosedLoop.step_n(-1) {fmt(one)} steps/s")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Table I and Fig. 2 of the paper from Python: the three cases of `awquad paper`, the table
as the CLI prints it, and the trajectories (top view) drawn with matplotlib.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/table1.py --out out/py_table1
    (--duration S shortens the runs, e.g. for a quick check)
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

import awquad  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/py_table1")
    ap.add_argument("--duration", type=float, default=None, help="simulated time [s] (default: the paper's 30)")
    a = ap.parse_args()

    sc = awquad.Scenario.paper()
    if a.duration is not None:
        sc.set("simulation.duration", a.duration)
    res = awquad.run_cases(sc)  # == awquad.paper() for the unchanged scenario
    print(res.table)
    for r in res:
        print(f"{r.case:28s} distance {r.metrics['distance_m']:.4f} m  paper "
              f"{r.metrics['paper_distance_m']} m  outcome {r.outcome}")

    os.makedirs(a.out, exist_ok=True)
    fig, ax = plt.subplots(figsize=(3.5, 3.0))
    for ob in sc.get("obstacles"):
        if ob["type"] == "cylinder":
            ax.add_patch(Circle(ob["center"][:2], ob["radius"], color="0.8"))
    styles = ["-", "--", ":"]
    for r, ls in zip(res, styles):
        ax.plot(r.trace["x"], r.trace["y"], ls, label=r.case)
    start, goal = sc.get("mission.start"), sc.get("mission.goal")
    ax.plot(*start[:2], "ko", ms=3)
    ax.plot(*goal[:2], "k*", ms=6)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.legend(fontsize=6)
    ax.set_title("Fig. 2: trajectories, top view", fontsize=8)
    path = os.path.join(a.out, "fig2_top.png")
    fig.tight_layout()
    fig.savefig(path, dpi=200)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write(res.table)
    print(f"wrote {path} and {a.out}/table.md")


if __name__ == "__main__":
    main()

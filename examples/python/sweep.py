#!/usr/bin/env python3
"""A gust-magnitude sweep from Python, locally on threads or on a Dask cluster, with the
distance of each case plotted against the gust (results identical to `awquad sweep`).

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/sweep.py --out out/py_sweep
    ... --dask 2            # on a dask.distributed LocalCluster of 2 worker processes
    ... --scheduler tcp://host:8786   # on an existing Dask cluster (docs/scaling.md)
    ... --step 1.5 --duration 8        # a smaller, faster variant
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import awquad  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/py_sweep")
    ap.add_argument("--step", type=float, default=0.25, help="gust magnitude step [N] over 0..3")
    ap.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    ap.add_argument("--dask", type=int, default=0, help="run on a LocalCluster of N workers")
    ap.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    a = ap.parse_args()

    study = {"name": "py_gust_magnitude", "params": [f"wind.magnitude=0:{a.step}:3"]}
    if a.duration is not None:
        study["sets"] = [f"simulation.duration={a.duration}"]

    if a.scheduler or a.dask:
        from distributed import Client, LocalCluster
        if a.scheduler:
            client, cluster = Client(a.scheduler), None
        else:
            cluster = LocalCluster(n_workers=a.dask, threads_per_worker=1, dashboard_address=None)
            client = Client(cluster)
        try:
            res = awquad.sweep(study, client=client)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    else:
        res = awquad.sweep(study)

    res.write(a.out)  # results.csv, sweep.toml, scenario.toml as `awquad sweep --no-plots`
    df = res.to_pandas()
    fig, ax = plt.subplots(figsize=(3.5, 2.5))
    for case, g in df.groupby("case", sort=False):
        ax.plot(g["wind.magnitude"], g["distance_m"], marker=".", label=case)
    ax.set_xlabel("gust magnitude [N]")
    ax.set_ylabel("distance [m]")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "distance_vs_gust.png"), dpi=200)
    print(df[["wind.magnitude", "case", "outcome", "distance_m"]].to_string(index=False))
    print(f"wrote {a.out}/results.csv and {a.out}/distance_vs_gust.png ({len(res)} runs)")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""HDF5 trace round trip (docs/trace.md): awquad writes trace.csv and trace.h5 of the same run;
h5py reads every column back equal to the CSV to the last bit, with its unit, and the file
holds the resolved scenario and the summary of the run.

usage: h5_roundtrip.py AWQUAD_BIN WORK_DIR
"""
import csv
import math
import os
import shutil
import struct
import subprocess
import sys

try:
    import h5py
except ImportError:
    print("h5py is missing (Debian: python3-h5py, installed by scripts/install-deps.sh): skipped")
    sys.exit(77)

# A few units by column (docs/trace.md); every column must have a non-empty one.
EXPECTED_UNITS = {"t": "s", "x": "m", "vz": "m/s", "phi": "rad", "p": "rad/s", "T_cmd": "N",
                  "tau1_cmd": "N*m", "u_d_dot": "m/s^2", "omega1_d_dot": "rad/s^2", "n_e": "1",
                  "any_sat": "1"}


def bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def main():
    awquad, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    out = os.path.join(work, "out")
    subprocess.run([awquad, "paper", "--no-figures", "-q", "--trace-format", "both",
                    "--set", "simulation.duration=2", "--out", out], check=True, timeout=120)
    with open(os.path.join(out, "scenario.toml"), encoding="utf-8") as f:
        scenario = f.read()
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
        summary = f.read()
    cases = sorted(d for d in os.listdir(out) if os.path.isdir(os.path.join(out, d)))
    assert len(cases) == 3, cases
    for case in cases:
        with open(os.path.join(out, case, "trace.csv"), newline="") as f:
            rows = list(csv.reader(f))
        header, body = rows[0], rows[1:]
        with h5py.File(os.path.join(out, case, "trace.h5"), "r") as h:
            assert h.attrs["case"] == case, h.attrs["case"]
            assert h.attrs["format"] == "awquad-trace-1"
            assert h["scenario"][()].decode("utf-8") == scenario, "scenario differs"
            assert h["summary"][()].decode("utf-8") == summary, "summary differs"
            g = h["trace"]
            assert list(g.attrs["columns"]) == header, "column order differs from the CSV header"
            assert sorted(g.keys()) == sorted(header)
            for j, name in enumerate(header):
                ds = g[name]
                unit = ds.attrs["unit"]
                assert isinstance(unit, str) and unit, (name, unit)
                if name in EXPECTED_UNITS:
                    assert unit == EXPECTED_UNITS[name], (name, unit)
                assert ds.dtype == "<f8" and ds.shape == (len(body),), (name, ds.dtype, ds.shape)
                values = ds[()]
                for k, row in enumerate(body):
                    want = float(row[j])
                    got = float(values[k])
                    if not (bits(got) == bits(want) or (math.isnan(got) and math.isnan(want))):
                        raise AssertionError(f"{case}/{name} row {k}: h5 {got!r} != csv {want!r}")
        print(f"{case}: {len(header)} columns x {len(body)} rows equal")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()

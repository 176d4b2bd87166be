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
    check_selected_columns(awquad, work)
    shutil.rmtree(work, ignore_errors=True)


# --trace-columns state,rotors,T_cmd with --trace-every 10: t plus exactly these columns, in file
# order, in both files; their values are those of the full trace at rows 0, 10, 20, ... and the
# last. The names are typed in from docs/trace.md's groups.
SELECTED = (["t", "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r"]
            + ["w1", "w2", "w3", "w4", "T_cmd", "qw", "qx", "qy", "qz"]
            + ["w1_cmd", "w2_cmd", "w3_cmd", "w4_cmd", "any_sat", "dist"])


def check_selected_columns(awquad, work):
    full, sel = os.path.join(work, "full"), os.path.join(work, "sel")
    common = ["paper", "--no-figures", "-q", "--set", "simulation.duration=1.005"]
    subprocess.run([awquad] + common + ["--out", full], check=True, timeout=120)
    subprocess.run([awquad] + common + ["--out", sel, "--trace-format", "both", "--trace-every", "10",
                    "--trace-columns", "state,rotors,T_cmd"], check=True, timeout=120)
    case = "case3_saturation_awc"
    with open(os.path.join(full, case, "trace.csv"), newline="") as f:
        rows = list(csv.reader(f))
    fheader, fbody = rows[0], rows[1:]
    want_header = [c for c in fheader if c in SELECTED]
    assert sorted(want_header) == sorted(SELECTED), sorted(set(SELECTED) - set(want_header))
    keep = list(range(0, len(fbody), 10))
    if keep[-1] != len(fbody) - 1:
        keep.append(len(fbody) - 1)
    want = [[fbody[k][fheader.index(c)] for c in want_header] for k in keep]
    with open(os.path.join(sel, case, "trace.csv"), newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == want_header, rows[0]
    assert rows[1:] == want, "selected CSV values differ from the full trace's"
    with h5py.File(os.path.join(sel, case, "trace.h5"), "r") as h:
        g = h["trace"]
        assert list(g.attrs["columns"]) == want_header
        assert sorted(g.keys()) == sorted(want_header), sorted(g.keys())
        for j, name in enumerate(want_header):
            values = g[name][()]
            assert len(values) == len(keep), (name, len(values), len(keep))
            for r, k in enumerate(keep):
                assert bits(float(values[r])) == bits(float(fbody[k][fheader.index(name)])), (name, k)
    print(f"--trace-columns: {len(want_header)} of {len(fheader)} columns x {len(keep)} rows, CSV and HDF5")


if __name__ == "__main__":
    main()

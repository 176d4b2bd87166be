"""awquad.design() returns design.json of `awquad design` (gains, eigenvalues, status)."""
import json

import pytest

import awquad
from conftest import run_cli


def test_design_equals_cli(awquad_bin, tmp_path):
    proc = run_cli(awquad_bin, "design", "--fix-K-omega-attitude", "0.9605", "--fix-K-omega-thrust",
                   "0.9019", "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    d = awquad.design(fix_K_omega_attitude=0.9605, fix_K_omega_thrust=0.9019)
    text = d.pop("text")
    assert d == json.loads((tmp_path / "design.json").read_text())
    assert text in proc.stdout
    assert d["status"] == "Designed"
    assert len(d["attitude_lmi21"]["eigenvalues"]) == 2
    assert d["K_omega_i"] == [0.9605] * 3


def test_design_errors():
    with pytest.raises(awquad.InputError):
        awquad.design(fix_K_omega_attitude=-1.0)

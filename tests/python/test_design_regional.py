"""awquad.design.regional_aw / quadrotor_regional / linear_plant: numpy in and out, the CLI's
numbers, a closed form, and bad input as a status with a message."""
import numpy as np

import awquad
from conftest import run_cli


def test_scalar_closed_form():
    # x' = a x + b sat(k x), a = 1, b = 2, k = -1.5: region of attraction |x| < b/a = 2.
    r = awquad.design.regional_aw([[1.0 + 2.0 * -1.5]], [[-2.0]], [[-1.5]], [-1.0], [1.0],
                                  discrete=False)
    assert r["status"] == "Designed", r["message"]
    assert 0.99 * 2.0 <= r["radius"] <= 2.0 * (1 + 1e-9)
    assert isinstance(r["P"], np.ndarray) and r["P"].shape == (1, 1)
    assert r["check"]["passed"]


def test_own_discrete_plant_with_synthesis():
    # A double integrator with a PD law at 100 Hz and a PI-like controller state to inject into.
    h = 0.01
    Ap = np.array([[1.0, h], [0.0, 1.0]])
    Bp = np.array([[h * h / 2], [h]])
    Kx = np.array([[-4.0, -3.0, -1.0]])           # u = K [x; xc]
    A = np.zeros((3, 3))
    A[:2, :2] = Ap + Bp @ Kx[:, :2]
    A[:2, 2:] = Bp @ Kx[:, 2:]
    A[2, 0] = h * 1.0
    A[2, 2] = 1.0
    B_psi = np.vstack([-Bp, [[0.0]]])
    R = np.array([[0.0], [0.0], [1.0]])
    ana = awquad.design.regional_aw(A, B_psi, Kx, [-1.0], [1.0])
    syn = awquad.design.regional_aw(A, B_psi, Kx, [-1.0], [1.0], R)
    assert ana["status"] == "Designed", ana["message"]
    assert syn["status"] == "Designed", syn["message"]
    assert syn["eta"] >= 0.99 * ana["eta"]
    assert syn["E"].shape == (1, 1)


def test_bad_input_is_a_status():
    r = awquad.design.regional_aw(np.eye(2), [[1.0], [0.0]], [[1.0, 0.0, 0.0]], [-1.0], [1.0])
    assert r["status"] == "InvalidInput"
    assert "RegionalAwRequest.K" in r["message"]
    r = awquad.design.regional_aw([[0.5]], [[-1.0]], [[-0.3]], [-1.0], [0.0])
    assert r["status"] == "InvalidInput" and "limit of zero" in r["message"]
    r = awquad.design.regional_aw([[0.8]], [[-0.1]], [[-2.0]], [-1.0], [1.0], global_design=True)
    assert r["status"] == "Infeasible" and "global design" in r["message"]


def test_quadrotor_matches_cli(awquad_bin):
    d = awquad.design.quadrotor_regional()
    assert d["status"] == "Designed", d["message"]
    assert d["loop"]["A"].shape == (18, 18)
    proc = run_cli(awquad_bin, "design", "--antiwindup", "regional")
    assert proc.returncode == 0, proc.stderr
    assert "Status: Designed" in proc.stdout
    assert "Independent check (physical units, no LMI variable): passed" in proc.stdout
    # The same loop redesigned from its numpy matrices gives a certificate too.
    L = d["loop"]
    r = awquad.design.regional_aw(L["A"], L["B_psi"], L["K"], L["u_lower"], L["u_upper"], L["R"],
                                  state_scale=L["state_scale"], state_bound=L["state_bound"])
    assert r["status"] == "Designed"
    assert abs(r["eta"] - d["eta"]) <= 1e-6 * d["eta"]


def test_linear_plant():
    p = awquad.design.linear_plant()
    assert p["A"].shape == (12, 12) and p["B"].shape == (12, 4)
    assert np.all(np.abs(np.linalg.eigvals(p["A"])) == 0.0)  # hover: a chain of integrators
    assert abs(p["thrust_N"] - 1.01 * 9.81) < 1e-12

#!/usr/bin/env python3
"""A controller written in Python, flown by the C++ closed loop against the paper's AWC.

RatePID is a common flight-stack structure: velocity PI -> thrust vector -> attitude
(geometric error, yaw held at 0) -> body-rate PID with the integrators clamped (the usual
anti-windup of flight stacks). It flies the paper scenario's saturated case (case 3's rotors
and gust) in place of the paper's AWC controller; both are compared on the same case.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/custom_controller.py --out out/py_pid
    (--duration S shortens the runs)

A controller subclasses awquad.Controller (call super().__init__()) and overrides
step(state, vel_c_W) -> [T, tau1, tau2, tau3] [N, N m]; reset(state) and commit(actuators)
are optional. `state` holds float64 arrays p_W, v_W, q_WB (w, x, y, z), omega_B, accel_W and
the float t (SI, world z down), refilled in place every step: copy what you keep.
"""
import argparse
import math
import os

import awquad


def clamp(x, lo, hi):
    return lo if x < lo else hi if x > hi else x


class RatePID(awquad.Controller):
    """Velocity PI, geometric attitude P, body-rate PID with clamped integrators."""

    def __init__(self, sc, kv=2.0, kv_i=0.5, iv_max=1.0, k_att=8.0, kp_rate=25.0, ki_rate=10.0,
                 ir_max=0.5, tilt_max_deg=35.0):
        super().__init__()
        self.m = sc.get("vehicle.mass")
        self.g = sc.get("vehicle.gravity")
        self.J = sc.get("vehicle.inertia")
        self.dt = 1.0 / sc.get("simulation.control_rate_hz")
        self.kv, self.kv_i, self.iv_max = kv, kv_i, iv_max
        self.k_att, self.kp, self.ki, self.ir_max = k_att, kp_rate, ki_rate, ir_max
        self.tan_tilt = math.tan(math.radians(tilt_max_deg))
        self.reset(None)

    def reset(self, state):
        self.iv = [0.0, 0.0, 0.0]
        self.ir = [0.0, 0.0, 0.0]

    def step(self, s, vc):
        v, q, w = s["v_W"].tolist(), s["q_WB"].tolist(), s["omega_B"].tolist()
        vc = vc.tolist()
        dt, m, g, J = self.dt, self.m, self.g, self.J
        # Velocity PI (W, z down) with the integrator clamped.
        a = [0.0] * 3
        for i in range(3):
            e = vc[i] - v[i]
            self.iv[i] = clamp(self.iv[i] + e * dt, -self.iv_max, self.iv_max)
            a[i] = self.kv * e + self.kv_i * self.iv[i]
        # Thrust vector: m dv/dt = m g e3 - T R e3, so T R e3 = m (g e3 - a); tilt limited.
        f = [-m * a[0], -m * a[1], m * (g - a[2])]
        f[2] = max(f[2], 0.2 * m * g)
        h = math.hypot(f[0], f[1])
        if h > self.tan_tilt * f[2]:
            f[0] *= self.tan_tilt * f[2] / h
            f[1] *= self.tan_tilt * f[2] / h
        n = math.sqrt(f[0] ** 2 + f[1] ** 2 + f[2] ** 2)
        zd = [f[0] / n, f[1] / n, f[2] / n]
        # R_WB from q (w, x, y, z).
        qw, qx, qy, qz = q
        R = [[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)],
             [2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)],
             [2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)]]
        T = f[0] * R[0][2] + f[1] * R[1][2] + f[2] * R[2][2]  # f along the body z axis
        # Desired attitude: body z = zd, yaw 0 (x axis toward W x).
        yd = [0.0, zd[2], -zd[1]]  # zd x [1, 0, 0]
        ny = math.sqrt(yd[0] ** 2 + yd[1] ** 2 + yd[2] ** 2)
        yd = [c / ny for c in yd]
        xd = [yd[1] * zd[2] - yd[2] * zd[1], yd[2] * zd[0] - yd[0] * zd[2], yd[0] * zd[1] - yd[1] * zd[0]]
        Rd = [[xd[i], yd[i], zd[i]] for i in range(3)]
        # e_R = 1/2 vee(Rd^T R - R^T Rd).
        E = [[sum(Rd[k][i] * R[k][j] - R[k][i] * Rd[k][j] for k in range(3)) for j in range(3)]
             for i in range(3)]
        eR = [0.5 * E[2][1], 0.5 * E[0][2], 0.5 * E[1][0]]
        # Body-rate PID with clamped integrators.
        tau = [0.0] * 3
        Jw = [J[0] * w[0], J[1] * w[1], J[2] * w[2]]
        gyro = [w[1] * Jw[2] - w[2] * Jw[1], w[2] * Jw[0] - w[0] * Jw[2], w[0] * Jw[1] - w[1] * Jw[0]]
        for i in range(3):
            e = -self.k_att * eR[i] - w[i]
            self.ir[i] = clamp(self.ir[i] + e * dt, -self.ir_max, self.ir_max)
            tau[i] = J[i] * (self.kp * e + self.ki * self.ir[i]) + gyro[i]
        return [T, tau[0], tau[1], tau[2]]


class Hover(awquad.Controller):
    """The least a controller can do (constant hover thrust): the cost of the Python call."""

    def __init__(self, sc):
        super().__init__()
        self.u = [sc.get("vehicle.mass") * sc.get("vehicle.gravity"), 0.0, 0.0, 0.0]

    def step(self, s, vc):
        return self.u


class Echo(awquad.Controller):
    """The paper's controller called from Python: reproduces the C++ run."""

    def __init__(self, sc, case):
        super().__init__()
        self.inner = awquad.PaperController(sc, case)

    def reset(self, state):
        self.inner.reset(state)

    def step(self, s, vc):
        return self.inner.step(s, vc)

    def commit(self, act):
        self.inner.commit(act)


def bench_controllers(sc):
    """For bench/python_bench.py."""
    return [("Hover: constant thrust", Hover(sc)), ("RatePID", RatePID(sc))]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/py_pid")
    ap.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    ap.add_argument("--case", default="3", help="the case whose saturation and gust are flown")
    a = ap.parse_args()
    sc = awquad.Scenario.paper()
    if a.duration is not None:
        sc.set("simulation.duration", a.duration)
    awc = awquad.run(sc, case=a.case)
    pid = awquad.run(sc, case=a.case, controller=RatePID(sc))
    print("| controller | outcome | distance [m] | arrival [s] | min clearance [m] | rotor saturated [% time] |")
    print("|---|---|---:|---:|---:|---:|")
    for name, r in (("paper AWC (C++)", awc), ("RatePID (Python)", pid)):
        m = r.metrics
        arr = "-" if m["arrival_time_s"] is None else f"{m['arrival_time_s']:.3f}"
        print(f"| {name} | {m['outcome']} | {m['distance_m']:.4f} | {arr} | "
              f"{m['min_clearance_m']:.3f} | {m['saturated_percent']:.1f} |")
    os.makedirs(a.out, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(3.5, 3.0))
    for ob in sc.get("obstacles"):
        if ob["type"] == "cylinder":
            ax.add_patch(plt.Circle(ob["center"][:2], ob["radius"], color="0.8"))
    ax.plot(awc.trace["x"], awc.trace["y"], "-", label="paper AWC")
    ax.plot(pid.trace["x"], pid.trace["y"], "--", label="RatePID (Python)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "trajectories.png"), dpi=200)
    print(f"wrote {a.out}/trajectories.png")


if __name__ == "__main__":
    main()

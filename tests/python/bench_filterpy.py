"""Time filterpy 2.0's ExtendedKalmanFilter running the same cycle as the Rust default mode.

Not part of the test suite (it asserts nothing); `cargo xtask bench` runs it next to the Rust
benchmarks, or by hand:

    target/venv/bin/python tests/python/bench_filterpy.py [--states 37] [--seconds 20] [--json]

It builds the filter the way model/src/nav does: [eta; nu] (12 states) plus, with
--states 21, the IMU velocity bias (3), attitude bias (3), range scale (1) and water current
(north, east; it enters the drag through the relative velocity) as Gauss-Markov states, and
with --states 29 also the surface current (north, east) and per buoy its north and east
position (driven by the surface current: b' = v_s) and its range bias, and with --states 32
also the gyro bias (3, after the buoys: the rate rows are omega + b_g), with --states 33
also the vertical water velocity c_D (state 32, the current's down component in the relative
velocity), and with --states 37 (the default mode, model/src/nav/tight.rs) also the four
model-mismatch factors (states 33..37: random constants; in the default configuration the
Rust benchmark times they are off, so their columns of F are zero here too); the process is eq. (6) of the paper (kinematics J(eta) nu and a
diagonal-mass MMT-300-like hydrodynamic model: quadratic drag, restoring forces), integrated
with Heun's method, F = I + dt * (analytic kinematics + finite-difference dynamics). Per 50 Hz
cycle: predict, IMU velocity (3), attitude (3), rates (3), depth (1), DVL (3, every 2nd
cycle), two slant ranges (every 50th cycle; with 29 or more states h = (1 + s)|p - b_i| + beta_i on the
buoy states), each an `update` call (filterpy's update uses the Joseph form). filterpy's `predict` is linear only, so the nonlinear prediction is done by
hand on `x` and `P`, as its documentation recommends.

Prints the mean wall time and the mean CPU time of the process (`time.process_time`, all
its threads, so a multi-threaded BLAS is counted too; other processes on a shared machine do
not inflate it) of one cycle; divide by the Rust criterion
figure (`tight_cycle_50hz_vehicle_model_cpu_time`) for the ratio. `--json` prints one JSON
object instead (`cycles`, `wall_s_per_cycle`, `cpu_s_per_cycle`), for `cargo xtask bench`.
"""

import argparse
import json
import time

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter

M = np.array([165.0, 359.0, 359.0, 1.62, 283.0, 283.0])  # diag(M_RB + M_A), kg, kg m^2
W, B = 1471.5, 1471.5
ZB = 0.07
DRAG = np.array([13.578, 910.624, 910.624, 5.0, 150.0, 150.0])
BUOYS = [np.array([-20.0, 60.0, 0.0]), np.array([80.0, 60.0, 0.0])]


def rotation(phi, theta, psi):
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    return np.array(
        [
            [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
            [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
            [-st, ct * sf, ct * cf],
        ]
    )


def euler_rate(phi, theta):
    cf, sf = np.cos(phi), np.sin(phi)
    ct, tt = np.cos(theta), np.tan(theta)
    return np.array([[1, sf * tt, cf * tt], [0, cf, -sf], [0, sf / ct, cf / ct]])


def dynamics(x, tau, current=np.zeros(2)):
    nu = x[6:12].copy()
    down = current[2] if len(current) > 2 else 0.0
    nu[0:3] -= rotation(*x[3:6]).T @ np.array([current[0], current[1], down])
    g = np.array(
        [
            (W - B) * np.sin(x[4]),
            -(W - B) * np.cos(x[4]) * np.sin(x[3]),
            -(W - B) * np.cos(x[4]) * np.cos(x[3]),
            ZB * B * np.cos(x[4]) * np.sin(x[3]),
            ZB * B * np.sin(x[4]),
            0.0,
        ]
    )
    return (tau - DRAG * nu * np.abs(nu) - g) / M


def f(x, tau, current=np.zeros(2)):
    out = np.zeros(12)
    out[0:3] = rotation(*x[3:6]) @ x[6:9]
    out[3:6] = euler_rate(x[3], x[4]) @ x[9:12]
    out[6:12] = dynamics(x, tau, current)
    return out


def jacobian(x, tau, current):
    """df/d[x, current]: 12 x (12 + len(current)) by forward differences (as the Rust dynamics
    block)."""
    F = np.zeros((12, 12 + len(current)))
    h = 1e-6
    base = f(x, tau, current)
    for c in range(3, 12):
        xp = x.copy()
        xp[c] += h
        F[:, c] = (f(xp, tau, current) - base) / h
    for c in range(len(current)):
        cp = current.copy()
        cp[c] += h
        F[:, 12 + c] = (f(x, tau, cp) - base) / h
    return F


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--states", type=int, default=37, choices=[12, 21, 29, 32, 33, 37])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    n = args.states
    dt = 0.02
    ekf = ExtendedKalmanFilter(dim_x=n, dim_z=1)
    ekf.x = np.zeros(n)
    ekf.x[2], ekf.x[5], ekf.x[6] = 15.0, 0.5, 1.0
    ekf.P = np.eye(n) * 0.05
    buoys = n >= 29
    if buoys:
        for i, b in enumerate(BUOYS):
            ekf.x[23 + 3 * i : 25 + 3 * i] = b[0:2]
    q = np.zeros(n)
    q[0:6] = 1e-6 * dt
    q[6:12] = 1e-3 * dt
    q[12:] = 1e-8
    Q = np.diag(q)
    tau = np.array([40.0, 0, 0, 0, 0, 0])

    def unit_rows(idx, extra=None):
        H = np.zeros((len(idx), n))
        for r, i in enumerate(idx):
            H[r, i] = 1.0
            if extra is not None and n > 12:
                H[r, extra[r]] = 1.0
        return H

    H_imu = unit_rows([6, 7, 8], [12, 13, 14])
    H_att = unit_rows([3, 4, 5], [15, 16, 17])
    H_rate = unit_rows([9, 10, 11], [29, 30, 31] if n >= 32 else None)
    H_dvl = unit_rows([6, 7, 8])
    H_depth = unit_rows([2])

    def lin(H):
        return (lambda x: H), (lambda x: H @ x)

    def range_fns(b):
        bi = 23 + 3 * next(i for i, c in enumerate(BUOYS) if c is b)

        def buoy(x):
            return np.array([x[bi], x[bi + 1], b[2]]) if buoys else b

        def hj(x):
            d = x[0:3] - buoy(x)
            rho = np.linalg.norm(d)
            H = np.zeros((1, n))
            s = 1.0 + (x[18] if n > 12 else 0.0)
            H[0, 0:3] = s * d / rho
            if n > 12:
                H[0, 18] = rho
            if buoys:
                H[0, bi : bi + 2] = -s * d[0:2] / rho
                H[0, bi + 2] = 1.0
            return H

        def hx(x):
            s = 1.0 + (x[18] if n > 12 else 0.0)
            beta = x[bi + 2] if buoys else 0.0
            return np.array([s * np.linalg.norm(x[0:3] - buoy(x)) + beta])

        return hj, hx

    cycles = int(args.seconds / dt)
    start = time.perf_counter()
    cpu_start = time.process_time()
    for k in range(cycles):
        t = k * dt
        # nonlinear predict (Heun) + covariance with F = I + dt * df/dx
        x12 = ekf.x[:12]
        cur = ekf.x[19:21] if n > 12 else np.zeros(2)
        if n >= 33:
            cur = np.append(cur, ekf.x[32])
        k1 = f(x12, tau, cur)
        k2 = f(x12 + dt * k1, tau, cur)
        Fc = jacobian(x12, tau, cur)
        Phi = np.eye(n)
        Phi[:12, :12] += dt * Fc[:, :12]
        if n > 12:
            Phi[:12, 19:21] = dt * Fc[:, 12:14]
        if n >= 33:
            Phi[:12, 32] = dt * Fc[:, 14]
        if buoys:
            # the buoys drift with the surface current
            for i in range(2):
                for a in range(2):
                    Phi[23 + 3 * i + a, 21 + a] = dt
            ekf.x[23:29] = Phi[23:29, :] @ ekf.x
        ekf.x[:12] = x12 + 0.5 * dt * (k1 + k2)
        ekf.P = Phi @ ekf.P @ Phi.T + Q
        truth = np.array([t * 0.88, t * 0.48, 15.0])
        for H, z, r in [
            (H_imu, np.array([1.0, 0.0, 0.0]), 0.05**2),
            (H_att, np.array([0.0, 0.0, 0.5]), 0.01**2),
            (H_rate, np.zeros(3), 0.005**2),
            (H_depth, np.array([15.0]), 0.05**2),
        ]:
            hj, hx = lin(H)
            ekf.update(z, hj, hx, R=np.eye(len(z)) * r)
        if k % 2 == 0:
            hj, hx = lin(H_dvl)
            ekf.update(np.array([1.0, 0.0, 0.0]), hj, hx, R=np.eye(3) * 0.01**2)
        if k % 50 == 0:
            for b in BUOYS:
                hj, hx = range_fns(b)
                ekf.update(np.array([np.linalg.norm(truth - b)]), hj, hx, R=np.eye(1) * 0.01**2)
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    per, cpu_per = wall / cycles, cpu / cycles
    if args.json:
        print(json.dumps({"cycles": cycles, "wall_s_per_cycle": per, "cpu_s_per_cycle": cpu_per}))
    else:
        print(
            f"filterpy {n}-state EKF: {cycles} cycles in {wall:.3f} s: {per * 1e3:.3f} ms wall, "
            f"{cpu_per * 1e3:.3f} ms CPU per 50 Hz cycle"
        )


if __name__ == "__main__":
    main()

"""Three-dimensional optimal maneuvers: chainsat.maneuver against a hand-written CasADi Opti.

``.venv/bin/python bench/maneuvers3d.py`` times two problems and rewrites the table in
bench/README.md between its markers:

- a five-body chain (hub, then universal, revolute and universal hinges) slewed 30 deg in roll
  and 20 deg in yaw with its hinges moved, in 0.1 orbit, torque^2, 20 intervals: chainsat
  alone (IPOPT iterations, wall and CPU time including building the NLP, median of 3);
- the two-body hub_gimbal example (hub and a two-axis gimballed instrument), the same kind of
  slew, solved by chainsat and by the same problem posed in CasADi's ``Opti`` with the
  dynamics written by hand here: the Lagrangian of the two bodies in the orbiting frame, the
  hub's attitude in 3-2-1 Euler angles (far from their singularity on this slew), inertial
  kinetic energy about the composite mass centre, the second-order gravity potential of the
  mass centres and of each body's inertia, the gimbal springs; differentiated by CasADi,
  explicit Hermite-Simpson with torques linear per interval, the same objective, intervals,
  IPOPT options and tolerance. The two tools discretize different coordinates (quaternion and
  body rates against Euler angles and their rates), so their optima differ by the
  collocation error; they must agree to 2e-2 of the peak torque before a time is quoted.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

import chainsat
from chainsat.control.maneuver import maneuver
from chainsat.io.model_file import loads

ROOT = Path(__file__).resolve().parents[1]
MARK_START = "<!-- bench-control3d:start -->"
MARK_END = "<!-- bench-control3d:end -->"
AGREE = 2e-2

FIVE_BODY = """
name = "five_body_3d"
[orbit]
altitude_km = 700.0
[[body]]
name = "hub"
mass_kg = 600.0
inertia_kg_m2 = [200.0, 272.0, 328.0]
l_m = [1.0, 0.0, 0.0]
[[body]]
name = "arm1"
mass_kg = 20.0
inertia_kg_m2 = [0.5, 6.9, 6.9]
c_m = [1.0, 0.0, 0.0]
l_m = [2.0, 0.0, 0.0]
[[body]]
name = "arm2"
mass_kg = 20.0
inertia_kg_m2 = [0.5, 6.9, 6.9]
c_m = [1.0, 0.0, 0.0]
l_m = [2.0, 0.0, 0.0]
[[body]]
name = "arm3"
mass_kg = 10.0
inertia_kg_m2 = [0.3, 1.0, 1.0]
c_m = [0.5, 0.0, 0.0]
l_m = [1.0, 0.0, 0.0]
[[body]]
name = "tool"
mass_kg = 5.0
inertia_kg_m2 = [0.2, 0.3, 0.3]
c_m = [0.2, 0.0, 0.0]
[[hinge]]
kind = "universal"
axes = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
[[hinge]]
axis = [0.0, 1.0, 0.0]
[[hinge]]
axis = [0.0, 0.0, 1.0]
[[hinge]]
kind = "universal"
axes = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
"""


def _euler_matrix(e):
    """rot(e3, pitch) rot(e2, roll) rot(e1, yaw) (chainsat.rotations' 3-2-1)."""
    p, r, y = e[0], e[1], e[2]
    Rz = ca.vertcat(ca.horzcat(ca.cos(p), -ca.sin(p), 0), ca.horzcat(ca.sin(p), ca.cos(p), 0),
                    ca.horzcat(0, 0, 1))
    Ry = ca.vertcat(ca.horzcat(ca.cos(r), 0, ca.sin(r)), ca.horzcat(0, 1, 0),
                    ca.horzcat(-ca.sin(r), 0, ca.cos(r)))
    Rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, ca.cos(y), -ca.sin(y)),
                    ca.horzcat(0, ca.sin(y), ca.cos(y)))
    return ca.mtimes([Rz, Ry, Rx])


def _axis_rot(a, t):
    a = ca.DM(a)
    K = ca.vertcat(ca.horzcat(0, -a[2], a[1]), ca.horzcat(a[2], 0, -a[0]),
                   ca.horzcat(-a[1], a[0], 0))
    return ca.DM.eye(3) + ca.sin(t) * K + (1 - ca.cos(t)) * ca.mtimes(K, K)


def hand_dynamics(sc: chainsat.Spacecraft) -> ca.Function:
    """(x, dx, hub torque (body axes), gimbal torques) -> x'' for x = [pitch, roll, yaw, q1,
    q2] of a hub and one universal-jointed body, from their Lagrangian in the orbiting frame."""
    hub, inst = sc.bodies
    hinge = sc.hinges[0]
    om = sc.orbit.rate
    x, dx = ca.SX.sym("x", 5), ca.SX.sym("dx", 5)
    C0 = _euler_matrix(x[:3])
    R1 = ca.mtimes(_axis_rot(hinge.axes[0], x[3]), _axis_rot(hinge.axes[1], x[4]))
    C1 = ca.mtimes(C0, R1)
    # mass centres (hub's at its origin), about the composite mass centre
    g0 = ca.SX.zeros(3)
    g1 = ca.mtimes(C0, ca.DM(hub.l)) + ca.mtimes(C1, ca.DM(inst.c))
    mt = hub.mass + inst.mass
    cm = (hub.mass * g0 + inst.mass * g1) / mt
    t3 = ca.DM([0.0, 0.0, 1.0])
    kin, pot = 0, 0
    w_body = []
    for m, I, C, g in ((hub.mass, hub.inertia, C0, g0 - cm), (inst.mass, inst.inertia, C1,
                                                                g1 - cm)):
        dC = ca.reshape(ca.mtimes(ca.jacobian(ca.vec(C), x), dx), 3, 3)
        W = ca.mtimes(C.T, dC)  # skew of the body rate relative to F_t, body components
        w = ca.vertcat(W[2, 1], W[0, 2], W[1, 0])
        w_body.append(w)
        w_in = w + ca.mtimes(C.T, t3) * om  # inertial rate, body components
        v = ca.mtimes(ca.jacobian(g, x), dx) + om * ca.cross(t3, g)
        Ib = ca.DM(I)
        kin += 0.5 * m * ca.dot(v, v) + 0.5 * ca.mtimes([w_in.T, Ib, w_in])
        pot += -om**2 * m * (1.5 * g[0] ** 2 - 0.5 * ca.dot(g, g))
        I_ft = ca.mtimes([C, Ib, C.T])
        pot += 1.5 * om**2 * I_ft[0, 0]
    k = hinge.stiffness_per_dof()
    pot += 0.5 * (k[0] * x[3] ** 2 + k[1] * x[4] ** 2)
    lag = kin - pot
    tau, h = ca.SX.sym("tau", 3), ca.SX.sym("h", 2)
    Q = ca.mtimes(ca.jacobian(w_body[0], dx).T, tau) + ca.vertcat(0, 0, 0, h)
    mom = ca.gradient(lag, dx)
    M = ca.jacobian(mom, dx)
    rhs = Q + ca.gradient(lag, x) - ca.mtimes(ca.jacobian(mom, x), dx)
    return ca.Function("hand3d", [x, dx, tau, h], [ca.solve(M, rhs)])


def opti_maneuver(sc, x_target, T, N, hmax, tol=1e-9):
    """The two-body problem in Opti: explicit Hermite-Simpson on [x, dx], torques linear,
    |gimbal angles| <= hmax at the nodes and the midpoints."""
    f = hand_dynamics(sc)
    h = T / N
    opti = ca.Opti()
    X = opti.variable(10, N + 1)
    U = opti.variable(5, N + 1)
    scale = 1e-3

    def xdot(xx, u):
        return ca.vertcat(xx[5:], f(xx[:5], xx[5:], u[:3] * scale, u[3:] * scale))

    F = [xdot(X[:, k], U[:, k]) for k in range(N + 1)]
    for k in range(N):
        xm = 0.5 * (X[:, k] + X[:, k + 1]) + h / 8 * (F[k] - F[k + 1])
        um = 0.5 * (U[:, k] + U[:, k + 1])
        opti.subject_to(X[:, k + 1] - X[:, k] - h / 6 * (F[k] + 4 * xdot(xm, um) + F[k + 1])
                        == 0)
        opti.subject_to(opti.bounded(-hmax, xm[3:5], hmax))
    opti.subject_to(opti.bounded(-hmax, ca.vec(X[3:5, :]), hmax))
    opti.subject_to(X[:, 0] == 0)
    opti.subject_to(X[:5, N] == x_target)
    opti.subject_to(X[5:, N] == 0)
    J2 = 0
    for k in range(N):
        a, b = U[:, k] * scale, U[:, k + 1] * scale
        J2 += h / 3 * ca.sumsqr(ca.vertcat(a, b)) + h / 3 * ca.dot(a, b)
    opti.minimize(J2 / (scale**2 * T))
    s = np.linspace(0, 1, N + 1)
    opti.set_initial(X[:5, :], np.outer(x_target, 3 * s**2 - 2 * s**3))
    opti.set_initial(X[5:, :], np.outer(x_target, (6 * s - 6 * s**2) / T))
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 0, "sb": "yes", "tol": tol, "constr_viol_tol": tol / 10,
                 "max_iter": 3000, "mu_strategy": "adaptive"})
    sol = opti.solve()
    return {"u": np.asarray(sol.value(U)).T * scale, "J2": float(sol.value(J2)),
            "iterations": int(sol.stats()["iter_count"])}


def _timed(fn, reps):
    walls, cpus, out = [], [], None
    for _ in range(reps):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return out, float(np.median(walls)), float(np.median(cpus))


def main() -> int:
    import platform

    reps = 3
    rows = []
    # five bodies, chainsat alone
    five = loads(FIVE_BODY)
    T5 = 0.1 * five.orbit.period
    tgt5 = {"hub.roll": np.radians(30.0), "hub.yaw": np.radians(20.0),
            "arm1.q1": np.radians(20.0), "arm2.q1": np.radians(-15.0),
            "tool.q2": np.radians(10.0)}

    def ours5():
        return maneuver(five, tgt5, T5, intervals=20)

    ours5()
    r5, w5, c5 = _timed(ours5, reps)
    rows.append(["five bodies (universal, revolute, revolute, universal), torque^2, 20 "
                 "intervals", str(r5.iterations), f"{w5:.2f} s / {c5:.2f} s", "-", "-", "-",
                 "-"])
    print(" | ".join(rows[-1]), flush=True)
    # two bodies, chainsat against Opti
    two = chainsat.load(ROOT / "examples" / "hub_gimbal.toml")
    T2 = 0.1 * two.orbit.period
    N = 40
    e = np.radians([0.0, 30.0, 20.0])
    q1 = np.radians(40.0)
    hmax = np.radians(45.0)
    x_target = np.r_[e, q1, 0.0]

    def ours2():
        return maneuver(two, {"hub.roll": e[1], "hub.yaw": e[2], "instrument.q1": q1}, T2,
                        intervals=N, hinge_limits=hmax)

    def peer2():
        return opti_maneuver(two, x_target, T2, N, hmax)

    ours2()
    peer2()
    r2, w2, c2 = _timed(ours2, reps)
    o2, wo, co = _timed(peer2, reps)
    diff = float(np.abs(o2["u"] - r2.u).max() / np.abs(r2.u).max())
    ok = diff < AGREE
    q = (lambda x: x) if ok else (lambda x: "NOT QUOTED")
    rows.append([f"hub_gimbal (two bodies, universal gimbal), torque^2, gimbal angles <= 45 "
                 f"deg, {N} intervals",
                 str(r2.iterations), f"{w2:.2f} s / {c2:.2f} s", str(o2["iterations"]),
                 q(f"{wo:.2f} s / {co:.2f} s"),
                 f"{diff:.1e} (cost {r2.objective_value / o2['J2'] - 1:+.1e})",
                 q(f"{wo / w2:.1f}x / {co / c2:.1f}x")])
    print(" | ".join(rows[-1]), flush=True)
    head = ["problem (hub 30 deg roll, 20 deg yaw and hinges moved, 0.1 orbit, rest to rest)",
            "chainsat IPOPT iterations", "chainsat wall / CPU time (build + solve)",
            "Opti (hand-written 3-D dynamics) iterations", "Opti wall / CPU time",
            "largest torque difference / peak (cost difference)",
            "Opti time / chainsat (wall / CPU)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    load = open("/proc/loadavg").read().split()[0] if Path("/proc/loadavg").exists() else "?"
    report = (f"Latest run: {stamp}; Python {platform.python_version()}, CasADi "
              f"{ca.__version__}; load average at the end {load} on 2 cores (wall times are "
              "noisy when the box is shared). Medians of 3 after a warm-up call.\n\n"
              + "\n".join(lines) + "\n")
    readme = ROOT / "bench" / "README.md"
    body = readme.read_text()
    if MARK_START in body and MARK_END in body:
        head_, rest = body.split(MARK_START, 1)
        _, tail = rest.split(MARK_END, 1)
        body = f"{head_}{MARK_START}\n{report}{MARK_END}{tail}"
    else:
        body += f"\n### Three-dimensional maneuvers\n\n{MARK_START}\n{report}{MARK_END}\n"
    readme.write_text(body)
    return 0


if __name__ == "__main__":
    sys.exit(main())

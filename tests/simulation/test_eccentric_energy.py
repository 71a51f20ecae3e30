"""The energy balance on an eccentric orbit, where nothing is conserved.

Derivation (by hand, independent of the code's right-hand side). In the non-rotating frame
that falls with the composite mass centre O, body k has mass centre G_k (from O, held at O on
its orbit), velocity v_k + nu' t3 x G_k (v_k relative to the orbital frame F_t), angular
velocity w_k + nu' t3 (w_k relative to F_t) and central inertia I_k (F_t components). Every
mass element feels the tidal field kappa (3 (x . t1) t1 - x), kappa = mu / r^3, whose
attitude-dependent potential is kappa W with

    W = sum_k [ 3/2 t1 . I_k t1 - m_k/2 (3 (G_k . t1)^2 - |G_k|^2) ]

(the trace of I_k is constant). With L = T - kappa W and T = T2 + T1 + T0 split by degree in
the generalized speeds (T2 = sum 1/2 m |v|^2 + 1/2 w . I w, T1 = nu' t3 . h_rel,
T0 = nu'^2 / 2 t3 . J_O t3), the Jacobi-like function

    H = T2 - T0 + kappa W

obeys dH/dt = -partial L / partial t. L depends on t only through nu'(t) and kappa(t):

    dH/dt = -nu'' h3 + kappa' W,   h3 = t3 . sum_k [m_k G_k x (v_k + nu' t3 x G_k)
                                                   + I_k (w_k + nu' t3)]

the t3 component of the inertial angular momentum about O. On the ellipse
(p = 1 - e^2, k = 1 + e cos nu): nu' = n k^2 / p^(3/2), nu'' = -2 n^2 e sin nu k^3 / p^3,
kappa = n^2 k^3 / p^3, kappa' = -3 n^2 e sin nu k^2 nu' / p^3. The test integrates dH/dt
along a simulated trajectory by quadrature and compares with H(t) - H(0).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_simpson

from chainsat.dynamics import articulated as ab
from chainsat.dynamics.spatial_model import SpatialModel
from chainsat.model import Body, Hinge, Orbit, Spacecraft
from chainsat.simulation.spatial import OutputTimes, Solver, simulate_spatial


def true_anomaly(n: float, e: float, t: np.ndarray) -> np.ndarray:
    """Kepler's equation from perigee at t = 0, by Newton's method."""
    M = n * t
    E = M.copy()
    for _ in range(60):
        E = E - (E - e * np.sin(E) - M) / (1.0 - e * np.cos(E))
    return 2.0 * np.arctan2(np.sqrt(1 + e) * np.sin(E / 2), np.sqrt(1 - e) * np.cos(E / 2))


def orbit_terms(n: float, e: float, nu: np.ndarray):
    p, k = 1.0 - e * e, 1.0 + e * np.cos(nu)
    rate = n * k**2 / p**1.5
    accel = -2.0 * n**2 * e * np.sin(nu) * k**3 / p**3
    kappa = n**2 * k**3 / p**3
    dkappa = -3.0 * n**2 * e * np.sin(nu) * k**2 * rate / p**3
    return rate, accel, kappa, dkappa


def quat_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def balance(t, H, dH):
    """max |H(t) - H(0) - int_0^t dH/dt|, relative to the largest |H(t) - H(0)|."""
    work = cumulative_simpson(dH, x=t, initial=0.0)
    change = H - H[0]
    return np.max(np.abs(change - work)) / np.max(np.abs(change)), np.max(np.abs(change))


def test_single_body_energy_balance_on_an_ellipse():
    e = 0.15
    inertia = np.array([30.0, 45.0, 55.0])
    sc = Spacecraft((Body("B0", 50.0, tuple(inertia)),), (),
                    Orbit("altitude_km", 700.0, eccentricity=e))
    n = sc.orbit.rate
    lay = SpatialModel.from_spacecraft(sc).layout
    q = np.array([0.95, 0.2, -0.15, 0.1])
    y0 = np.concatenate([q / np.linalg.norm(q), [0.4 * n, -0.3 * n, 0.5 * n]])
    res = simulate_spatial(sc, OutputTimes(1.0, 3000), Solver(rtol=1e-12, atol=1e-14), y0=y0)
    assert res.complete and lay.size == 7
    rate, accel, kappa, dkappa = orbit_terms(n, e, true_anomaly(n, e, res.t))
    H = np.empty(len(res.t))
    dH = np.empty(len(res.t))
    for i, y in enumerate(res.y):
        C = quat_matrix(y[:4])
        IF = C @ np.diag(inertia) @ C.T
        w = C @ y[4:7]
        w_abs = w + np.array([0.0, 0.0, rate[i]])
        W = 1.5 * IF[0, 0]
        H[i] = 0.5 * w @ IF @ w - 0.5 * rate[i] ** 2 * IF[2, 2] + kappa[i] * W
        dH[i] = -accel[i] * (IF @ w_abs)[2] + dkappa[i] * W
    rel, change = balance(res.t, H, dH)
    assert change > 1e-3 * np.max(np.abs(H))  # the orbit does change the energy
    assert rel < 1e-8


def test_chain_energy_balance_on_an_ellipse():
    # geometry (attitudes, mass-centre positions and velocities) from the chain's
    # kinematics; the balance itself from the formulas above
    e = 0.2
    bodies = (Body("B0", 100.0, (40.0, 60.0, 70.0), l=(1.0, 0.2, 0.0)),
              Body("B1", 20.0, (5.0, 8.0, 9.0), c=(0.8, 0.0, 0.1), l=(1.6, 0.0, 0.0)),
              Body("B2", 10.0, (2.0, 3.0, 4.0), c=(0.5, 0.1, 0.0)))
    stiffness = 0.02
    hinges = (Hinge(kind="spherical"), Hinge(axes=((0.0, 0.6, 0.8),), stiffness=stiffness))
    sc = Spacecraft(bodies, hinges, Orbit("altitude_km", 600.0, eccentricity=e))
    model = SpatialModel.from_spacecraft(sc)
    lay = model.layout
    n = sc.orbit.rate
    rng = np.random.default_rng(7)
    y0 = lay.from_planar(np.zeros(3), np.zeros(3))
    y0[:lay.nq] += rng.normal(size=lay.nq) * 0.1
    y0[lay.nq:] += rng.normal(size=lay.nv) * 0.5 * n
    y0 = lay.normalize(y0)
    res = simulate_spatial(sc, OutputTimes(1.0, 3000), Solver(rtol=1e-12, atol=1e-14), y0=y0)
    assert res.complete
    rate, accel, kappa, dkappa = orbit_terms(n, e, true_anomaly(n, e, res.t))
    data = model.create_data(float)
    m = np.array([b.mass for b in bodies])
    t3 = np.array([0.0, 0.0, 1.0])
    H = np.empty(len(res.t))
    dH = np.empty(len(res.t))
    revolute = lay.q_start[2]
    for i, y in enumerate(res.y):
        ab.kinematics(model.ints, model.props, model.omega, y, data.ws, data.tmp)
        T2 = T0 = h3 = W = 0.0
        for k in range(3):
            row = data.ws[k]
            G, v = row[ab.W_G:ab.W_G + 3], row[ab.W_VG:ab.W_VG + 3]
            w = row[ab.W_W:ab.W_W + 3]
            IF = row[ab.W_IC:ab.W_IC + 9].reshape(3, 3)
            T2 += 0.5 * m[k] * v @ v + 0.5 * w @ IF @ w
            T0 += 0.5 * rate[i] ** 2 * (m[k] * (G[0] ** 2 + G[1] ** 2) + IF[2, 2])
            h3 += (m[k] * np.cross(G, v + rate[i] * np.cross(t3, G))
                   + IF @ (w + rate[i] * t3))[2]
            W += 1.5 * IF[0, 0] - 0.5 * m[k] * (3.0 * G[0] ** 2 - G @ G)
        spring = 0.5 * stiffness * y[revolute] ** 2
        H[i] = T2 - T0 + kappa[i] * W + spring
        dH[i] = -accel[i] * h3 + dkappa[i] * W
    rel, change = balance(res.t, H, dH)
    assert change > 1e-3 * np.max(np.abs(H))
    assert rel < 1e-8

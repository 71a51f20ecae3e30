"""TEMPORARY stand-in for chainsat.simulation.simulate (contract subset) until it lands."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from scipy.integrate import solve_ivp

from chainsat.control.casadi_model import numeric_accelerations


def simulate(sc, orbits=10.0, model="exact", *, phi0=None, dphi0=None, absolute=False,
             body_torque=None, hinge_torque=None, rtol=1e-10, atol=1e-12, method="DOP853",
             samples_per_orbit=200, t_eval=None, backend="scipy", progress=None):
    assert model == "exact" and not absolute
    n = sc.n_bodies
    W = sc.orbit.rate
    p0, r0 = sc.initial.relative() if sc.initial is not None else (np.zeros(n), np.zeros(n))
    phi0 = p0 if phi0 is None else np.asarray(phi0, float)
    dphi0 = r0 if dphi0 is None else np.asarray(dphi0, float)
    tf = orbits * 2 * np.pi / W
    if t_eval is None:
        t_eval = np.linspace(0, tf, max(2, round(orbits * samples_per_orbit) + 1))

    def torque(f, t, p, d):
        if f is None:
            return np.zeros(n)
        return np.asarray(f(t, p, d) if callable(f) else f, float)

    def rhs(t, y):
        p, d = y[:n], y[n:]
        return np.concatenate([d, numeric_accelerations(sc.arrays, p, d,
                                                        torque(body_torque, t, p, d),
                                                        torque(hinge_torque, t, p, d))])

    sol = solve_ivp(rhs, (0, tf), np.concatenate([phi0, dphi0 * W]), method=method,
                    t_eval=t_eval, rtol=rtol, atol=atol)
    phi, dphi = sol.y[:n].T, sol.y[n:].T
    bt = np.array([torque(body_torque, t, p, d) for t, p, d in zip(sol.t, phi, dphi, strict=True)])
    ht = np.array([torque(hinge_torque, t, p, d) for t, p, d in zip(sol.t, phi, dphi, strict=True)])
    return SimpleNamespace(t=sol.t, orbits=W * sol.t / (2 * np.pi), phi=phi, dphi=dphi,
                           body_torque=bt, hinge_torque=ht, complete=sol.success,
                           message=sol.message, model=model, spacecraft=sc)

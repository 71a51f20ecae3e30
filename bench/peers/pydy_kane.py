"""PyDy: Kane's method (sympy.physics.mechanics) on the Table 1 chain in the orbiting frame.

The orbiting (Hill) frame is taken as the reference frame with its loads applied explicitly:
the tidal-plus-centrifugal force 3 Omega^2 m (e . t1) t1 and the Coriolis force
-2 Omega m t3 x v at each mass centre, and the gravity-gradient torque 3 Omega^2 t1 x I . t1
(Hablani Eq. 8) on each body. Mass-centre positions come from the kinematic identity
e_p = sum_k R(theta_k) v_pk (Eqs. 13-14), so the composite mass centre stays on the orbit.
The state is [theta, dtheta/dt] as in chainsat. Numerical values are substituted before code
generation (one fixed chain), which keeps the expressions small.
"""

from __future__ import annotations

import time

import numpy as np

from chainsat.dynamics import exact
from chainsat.model import ChainArrays


def derive(arrays: ChainArrays):
    """Kane's equations; returns (KanesMethod, q, u, Omega symbol)."""
    import sympy as sm
    import sympy.physics.mechanics as me

    n = arrays.n
    q = me.dynamicsymbols(f"q0:{n}")
    u = me.dynamicsymbols(f"u0:{n}")
    Om = sm.Symbol("Omega")
    H = me.ReferenceFrame("H")
    O = me.Point("O")
    O.set_vel(H, 0)
    frames = []
    for k in range(n):
        F = H.orientnew(f"F{k}", "Axis", (q[k], H.z))
        F.set_ang_vel(H, u[k] * H.z)
        frames.append(F)
    v = exact.mass_centre_vectors(arrays.m, arrays.l, arrays.c)
    bodies, loads = [], []
    for p in range(n):
        e = sum((sm.Float(v[p, k, 0]) * frames[k].x + sm.Float(v[p, k, 1]) * frames[k].y
                 for k in range(n) if np.any(v[p, k] != 0.0)), me.Vector(0))
        G = O.locatenew(f"G{p}", e)
        G.set_vel(H, e.dt(H))
        m = sm.Float(arrays.m[p])
        Ip = arrays.Ip[p]
        I = me.inertia(frames[p], sm.Float(Ip[0, 0]), sm.Float(Ip[1, 1]),
                       sm.Float(arrays.I33[p]), ixy=sm.Float(Ip[0, 1]))
        bodies.append(me.RigidBody(f"B{p}", G, frames[p], m, (I, G)))
        force = 3 * Om**2 * m * e.dot(H.x) * H.x - 2 * Om * m * H.z.cross(G.vel(H))
        loads.append((G, force))
        loads.append((frames[p], 3 * Om**2 * H.x.cross(I.dot(H.x))))
    kane = me.KanesMethod(H, q_ind=q, u_ind=u,
                          kd_eqs=[qk.diff() - uk for qk, uk in zip(q, u, strict=True)])
    kane.kanes_equations(bodies, loads)
    return kane, q, u, Om


def build(arrays: ChainArrays, generator: str) -> tuple[object, float]:
    """Right-hand side f(t, y) from PyDy's code generator; returns (f, build seconds)."""
    from pydy.codegen.ode_function_generators import generate_ode_function

    t0 = time.perf_counter()
    kane, q, u, Om = derive(arrays)
    rhs = generate_ode_function(kane.forcing_full, q, u, [Om],
                                mass_matrix=kane.mass_matrix_full, generator=generator)
    p = np.array([arrays.omega])

    def f(t: float, y: np.ndarray) -> np.ndarray:
        return rhs(y, t, p)

    return f, time.perf_counter() - t0

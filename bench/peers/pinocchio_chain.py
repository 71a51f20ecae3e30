"""Pinocchio: the same planar chain as a floating (x, y, theta) base plus revolute hinges.

The base is prismatic-x, prismatic-y, revolute-z (world-frame coordinates, so q' = v), then
one revolute-z joint per hinge. Pinocchio has no orbiting-frame field, so the loads are
computed in Python at every call and passed to ``aba`` as external forces: the tidal force
3 Omega^2 m x t1 and the Coriolis force -2 Omega m t3 x v at each mass centre (positions and
velocities from the composite mass centre) and the gravity-gradient torque (Eq. 8).
"""

from __future__ import annotations

import numpy as np

from chainsat.dynamics import exact
from chainsat.model import ChainArrays


def build_model(arrays: ChainArrays):
    """pin.Model of the chain; joint ids of the bodies."""
    import pinocchio as pin

    model = pin.Model()
    jx = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "base_x")
    jy = model.addJoint(jx, pin.JointModelPY(), pin.SE3.Identity(), "base_y")
    parent = model.addJoint(jy, pin.JointModelRZ(), pin.SE3.Identity(), "B0")
    ids = [parent]
    for k in range(arrays.n):
        if k > 0:
            place = pin.SE3(np.eye(3), np.r_[arrays.l[k - 1], 0.0])
            parent = model.addJoint(parent, pin.JointModelRZ(), place, f"B{k}")
            ids.append(parent)
        I3 = np.zeros((3, 3))
        I3[:2, :2] = arrays.Ip[k]
        I3[2, 2] = arrays.I33[k]
        inertia = pin.Inertia(float(arrays.m[k]), np.r_[arrays.c[k], 0.0], I3)
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    return model, ids


def initial_state(arrays: ChainArrays, y0: np.ndarray) -> np.ndarray:
    """[x, y, theta_0, phi_1.., rates] with the composite mass centre at rest at the origin."""
    n = arrays.n
    theta, dtheta = y0[:n], y0[n:]
    e0 = exact.mass_centres(arrays.m, arrays.l, arrays.c, theta)[0]
    v = exact.mass_centre_vectors(arrays.m, arrays.l, arrays.c)
    cs, sn = np.cos(theta), np.sin(theta)
    de0 = np.array([np.sum((-sn * v[0, :, 0] - cs * v[0, :, 1]) * dtheta),
                    np.sum((cs * v[0, :, 0] - sn * v[0, :, 1]) * dtheta)])
    q = np.r_[e0, theta[0], np.diff(theta)]
    return np.r_[q, de0, dtheta[0], np.diff(dtheta)]


def to_absolute(arrays: ChainArrays, x: np.ndarray) -> np.ndarray:
    """Peer state -> chainsat [theta, dtheta/dt]."""
    nq = arrays.n + 2
    return np.r_[np.cumsum(x[2:nq]), np.cumsum(x[nq + 2:])]


def make_rhs(arrays: ChainArrays):
    """f(t, x) with loads from Python and ``pin.aba`` with external forces."""
    import pinocchio as pin

    model, ids = build_model(arrays)
    data = model.createData()
    n = arrays.n
    nq = n + 2
    w = arrays.omega
    masses = arrays.m
    mtot = masses.sum()
    levers = [np.r_[arrays.c[k], 0.0] for k in range(n)]
    inert = [model.inertias[j].inertia.copy() for j in ids]
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    tau = np.zeros(nq)
    t1 = np.array([1.0, 0.0, 0.0])

    def f(_t: float, x: np.ndarray) -> np.ndarray:
        q, v = x[:nq], x[nq:]
        pin.forwardKinematics(model, data, q, v)
        pos, vel, rots = [], [], []
        for k, j in enumerate(ids):
            M = data.oMi[j]
            R = M.rotation
            nu = data.v[j]
            pos.append(M.translation + R @ levers[k])
            vel.append(R @ (nu.linear + np.cross(nu.angular, levers[k])))
            rots.append(R)
        pos = np.array(pos)
        vel = np.array(vel)
        g = masses @ pos / mtot
        gv = masses @ vel / mtot
        for k, j in enumerate(ids):
            m = masses[k]
            R = rots[k]
            d, dv = pos[k] - g, vel[k] - gv
            force = np.array([3 * w**2 * m * d[0] + 2 * w * m * dv[1], -2 * w * m * dv[0], 0.0])
            torque = 3 * w**2 * np.cross(t1, R @ inert[k] @ R.T @ t1)
            # to the joint frame: moment about the joint origin, local axes
            arm = pos[k] - data.oMi[j].translation
            fext[j] = pin.Force(R.T @ force, R.T @ (torque + np.cross(arm, force)))
        a = pin.aba(model, data, q, v, tau, fext)
        return np.r_[v, a]

    return f


def bare_aba(n: int):
    """A callable timing one bare ``pin.aba`` (no loads) on an n-body chain."""
    import common
    import pinocchio as pin

    arrays = common.boom(n)
    model, _ = build_model(arrays)
    data = model.createData()
    rng = np.random.default_rng(0)
    q = rng.normal(scale=0.1, size=model.nq)
    v = rng.normal(scale=1e-3, size=model.nv)
    tau = np.zeros(model.nv)
    return lambda: pin.aba(model, data, q, v, tau)

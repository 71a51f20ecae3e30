"""MuJoCo: the same planar chain (slide x, slide y, hinge z base; hinge z joints), no gravity.

MuJoCo has no orbiting-frame field either, so the loads are computed in Python before every
``mj_forward`` and applied through ``xfrc_applied`` (force and torque at each body's mass
centre, world axes): tidal, Coriolis and gravity-gradient, as for Pinocchio.
"""

from __future__ import annotations

import numpy as np

from chainsat.model import ChainArrays


def build_model(arrays: ChainArrays):
    """Compiled MjModel of the chain, built with MjSpec (XML nesting is limited to ~500)."""
    import mujoco

    spec = mujoco.MjSpec()
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    parent = spec.worldbody
    for k in range(arrays.n):
        pos = [0.0, 0.0, 0.0] if k == 0 else [*map(float, arrays.l[k - 1]), 0.0]
        body = parent.add_body(name=f"B{k}", pos=pos)
        if k == 0:
            body.add_joint(name="x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
            body.add_joint(name="y", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 1, 0])
        body.add_joint(name=f"h{k}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
        # Only I33 enters the planar motion (the gravity-gradient torque, which needs the
        # in-plane moments, is computed in Python). Table 1's moments break the triangle
        # inequality, which MuJoCo rejects, so the in-plane moments given to MuJoCo are I33.
        i33 = float(arrays.I33[k])
        body.explicitinertial = True
        body.mass = float(arrays.m[k])
        body.ipos = [*map(float, arrays.c[k]), 0.0]
        body.inertia = [i33, i33, i33]
        parent = body
    return spec.compile()


def make_rhs(arrays: ChainArrays):
    """f(t, x) for x = [x, y, theta_0, phi.., rates] (same state as the Pinocchio peer)."""
    import mujoco

    model = build_model(arrays)
    data = mujoco.MjData(model)
    n = arrays.n
    nq = n + 2
    w = arrays.omega
    masses = arrays.m
    mtot = masses.sum()
    bodies = list(range(1, n + 1))
    jac = np.zeros((3, model.nv))
    inert = []
    for k in range(n):
        I3 = np.zeros((3, 3))
        I3[:2, :2] = arrays.Ip[k]
        I3[2, 2] = arrays.I33[k]
        inert.append(I3)

    def f(_t: float, x: np.ndarray) -> np.ndarray:
        data.qpos[:] = x[:nq]
        data.qvel[:] = x[nq:]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        pos = data.xipos[1:].copy()
        vel = np.empty((n, 3))
        for k, b in enumerate(bodies):
            mujoco.mj_jacBodyCom(model, data, jac, None, b)
            vel[k] = jac @ data.qvel
        g = masses @ pos / mtot
        gv = masses @ vel / mtot
        for k, b in enumerate(bodies):
            m = masses[k]
            d, dv = pos[k] - g, vel[k] - gv
            R = data.xmat[b].reshape(3, 3)
            Iw = R @ inert[k] @ R.T
            data.xfrc_applied[b, :3] = [3 * w**2 * m * d[0] + 2 * w * m * dv[1],
                                        -2 * w * m * dv[0], 0.0]
            data.xfrc_applied[b, 3:] = [0.0, 0.0, 3 * w**2 * Iw[1, 0]]
        mujoco.mj_forward(model, data)
        return np.r_[x[nq:], data.qacc]

    return f


def bare_forward(n: int):
    """A callable timing one bare ``mj_forward`` on an n-body chain."""
    import common
    import mujoco

    model = build_model(common.boom(n))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    data.qpos[:] = rng.normal(scale=0.1, size=model.nq)
    data.qvel[:] = rng.normal(scale=1e-3, size=model.nv)
    return lambda: mujoco.mj_forward(model, data)

"""Applied forces at points of the bodies, through the one dynamics interface.

Each check uses a reference obtained apart from the recursion's handling of the loads:
Newton-Euler of one body from its own kinematics (finite differences along the state's
motion), a force pair against a couple (statics), the paper's planar Eqs. (37) and (39)
against the three-dimensional recursion, and the generalized force J^T F from finite
differences of the point's position.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import chainsat
from chainsat import rotations as rt
from chainsat.dynamics import articulated as ab
from chainsat.dynamics import spatial_model as sm
from chainsat.dynamics.system import PlanarDynamics, SpatialDynamics, dynamics_of
from chainsat.errors import ChainsatWarning
from tests.dynamics.spatial_strategies import spatial_chains, states
from tests.strategies import ROOT, chains


@pytest.fixture(scope="module")
def hub():
    return chainsat.load(ROOT / "examples" / "two_wing_hub.toml")


def _kin(model, y):
    data = model.create_data(float)
    ab.kinematics(model.ints, model.props, model.omega, y, data.ws, data.tmp)
    return data.ws.copy()


def test_a_force_at_a_wing_plate_is_in_its_hinge_load_as_newton_euler_predicts(hub):
    """Newton-Euler of wing_up alone, in the non-rotating frame falling with the composite
    mass centre: m a_G = F_H + F_tidal + F - (m / m_tot) F and dH_G/dt = T_H + (O - G) x F_H
    + (P - G) x F + gravity-gradient torque, with a_G and dH_G/dt from the wing's kinematics
    differentiated along the state's motion (central differences)."""
    dyn = SpatialDynamics(hub)
    model = dyn.spatial_model
    rng = np.random.default_rng(7)
    y = dyn.initial_state()
    y[model.layout.nq:] = rng.uniform(-2, 2, model.layout.nv) * model.omega
    n, k = hub.n_bodies, hub.body_names.index("wing_up")
    force = np.zeros((n, 3))
    force[k] = [0.02, -0.05, 0.01]                    # N, wing components
    point = np.zeros((n, 3))
    point[k] = [3.0, 0.4, 0.0]                        # a plate centre, from the hinge
    ydot = dyn.rhs(0.0, y, body_force=force, force_point=point)
    loads = dyn.hinge_loads(y[None], body_force=force, force_point=point)
    FH_b, TH_b = loads.force[0, k - 1], loads.torque[0, k - 1]

    W = model.omega
    t3 = np.array([0.0, 0.0, 1.0])
    h = 1e-3

    def body(yy):
        ws = _kin(model, yy)[k]
        C = ws[ab.W_C:ab.W_C + 9].reshape(3, 3)
        G, vG = ws[ab.W_G:ab.W_G + 3], ws[ab.W_VG:ab.W_VG + 3]
        w_in = ws[ab.W_W:ab.W_W + 3] + W * t3
        Ic = ws[ab.W_IC:ab.W_IC + 9].reshape(3, 3)
        # inertial velocity (F_t components) and angular momentum about G
        return C, ws[ab.W_H:ab.W_H + 3], G, vG + W * np.cross(t3, G), Ic @ w_in, Ic

    C, O, G, u, H, Ic = body(y)
    # inertial derivative of an F_t-component vector: d/dt in F_t plus Omega t3 x
    _, _, _, u_p, H_p, _ = body(y + h * ydot)
    _, _, _, u_m, H_m, _ = body(y - h * ydot)
    m, mtot = hub.bodies[k].mass, sum(b.mass for b in hub.bodies)
    a_G = (u_p - u_m) / (2 * h) + W * np.cross(t3, u)
    dH = (H_p - H_m) / (2 * h) + W * np.cross(t3, H)
    F = C @ force[k]
    P = O + C @ point[k]
    t1 = np.array([1.0, 0.0, 0.0])
    tidal = m * W**2 * (3 * G[0] * t1 - G)
    gg = 3 * W**2 * np.cross(t1, Ic @ t1)
    FH, TH = C @ FH_b, C @ TH_b
    np.testing.assert_allclose(m * a_G, FH + tidal + F - m / mtot * F, rtol=0, atol=1e-8)
    np.testing.assert_allclose(dH, TH + np.cross(O - G, FH) + np.cross(P - G, F) + gg,
                               rtol=0, atol=1e-8)
    # and the load really is there: without the force the hinge carries something else
    bare = dyn.hinge_loads(y[None]).force[0, k - 1]
    assert np.linalg.norm(bare - FH_b) > 1e-3


def test_a_couple_equals_a_force_pair(hub):
    """F at P1 and -F at P2 on one body: the couple (P1 - P2) x F (statics), on every route
    that takes forces."""
    n = hub.n_bodies
    rng = np.random.default_rng(3)
    for dyn in (SpatialDynamics(hub), dynamics_of(chainsat.load(ROOT / "examples" /
                                                                "table1.toml"))):
        n = dyn.spacecraft.n_bodies
        y = dyn.initial_state() if dyn.kind == "spatial" else np.concatenate(
            [rng.uniform(-0.3, 0.3, n), rng.uniform(-1, 1, n) * 1e-3])
        k = n - 1
        f = rng.uniform(-1, 1, 3) * 0.1
        p1, p2 = rng.uniform(-2, 2, 3), rng.uniform(-2, 2, 3)
        if dyn.kind == "planar":
            f[2] = p1[2] = p2[2] = 0.0
        # two calls, one force each, are linear in the forces: add their differences
        base = dyn.rhs(0.0, y)
        forces = np.zeros((n, 3))
        forces[k] = f
        pts = np.zeros((n, 3))
        pts[k] = p1
        d1 = dyn.rhs(0.0, y, body_force=forces, force_point=pts) - base
        pts[k] = p2
        d2 = dyn.rhs(0.0, y, body_force=-forces, force_point=pts) - base
        couple = np.cross(p1 - p2, f)
        if dyn.kind == "planar":
            bt = np.zeros(n)
            bt[k] = couple[2]
        else:
            bt = np.zeros((n, 3))
            bt[k] = couple
        dc = dyn.rhs(0.0, y, body_torque=bt) - base
        np.testing.assert_allclose(d1 + d2, dc, rtol=1e-6, atol=1e-14)


@settings(max_examples=30, deadline=None)
@given(sc=chains(min_bodies=1, max_bodies=5), seed=st.integers(0, 2**31 - 1))
def test_planar_eqs_37_39_equal_the_three_dimensional_route(sc, seed):
    """In-plane forces at in-plane points: the paper's planar route (Eqs. 37, 39) and the
    three-dimensional recursion give the same accelerations."""
    planar, spatial = PlanarDynamics(sc), SpatialDynamics(sc)
    n, omega = sc.n_bodies, sc.orbit.rate
    rng = np.random.default_rng(seed)
    y = np.concatenate([rng.uniform(-1.0, 1.0, n), rng.uniform(-2.0, 2.0, n) * omega])
    scale = omega**2 * (np.max(sc.arrays.I33)
                        + np.sum(sc.arrays.m) * (np.sum(np.abs(sc.arrays.l)) + 1.0) ** 2)
    force = np.zeros((n, 3))
    force[:, :2] = rng.uniform(-1, 1, (n, 2)) * scale / 3.0
    point = np.zeros((n, 3))
    point[:, :2] = rng.uniform(-3, 3, (n, 2))
    dy = planar.rhs(0.0, y, body_force=force, force_point=point)
    dy3 = spatial.rhs(0.0, planar.spatial_states(y), body_force=force, force_point=point)
    ddtheta = dy[n:]
    expected = np.concatenate([[0.0, 0.0, ddtheta[0]], np.diff(ddtheta)])
    tol = 1e-9 * max(np.max(np.abs(expected)), omega**2)
    np.testing.assert_allclose(dy3[spatial.layout.nq:], expected, rtol=0, atol=tol)
    if n > 1:  # and the hinge loads of both kinds carry the forces alike
        lp = planar.hinge_loads(y[None], body_force=force, force_point=point)
        l3 = spatial.hinge_loads(planar.spatial_states(y)[None], body_force=force,
                                 force_point=point)
        np.testing.assert_allclose(lp.force, l3.force, rtol=1e-9,
                                   atol=1e-9 * np.max(np.abs(l3.force)))


def _perturbed(layout, y, j, h):
    """The state moved by h along speed j's coordinate: a rotation about a body axis
    (right-multiplied quaternion) for B0 and ball joints, the angle otherwise."""
    yy = np.array(y, dtype=float)
    for k in range(layout.n):
        vs = layout.v_start[k] - layout.nq
        if not vs <= j < vs + layout.v_count[k]:
            continue
        qs = layout.q_start[k]
        if layout.kinds[k] in ("base", "spherical"):
            e = np.zeros(3)
            e[j - vs] = h
            yy[qs:qs + 4] = rt.quat_mul(yy[qs:qs + 4], rt.quat_from_rotvec(e))
        else:
            yy[qs + j - vs] += h
    return yy


@settings(max_examples=20, deadline=None)
@given(sc=spatial_chains(min_bodies=1, max_bodies=4, tree=True), data=st.data())
def test_the_generalized_force_of_a_force_at_a_point_is_J_transpose_F(sc, data):
    """Q_j = sum_k F_k . dP_k/dx_j (positions about the composite mass centre, so that it is
    held; central differences) equals the generalized force the recursion applies: the
    B0-torque and hinge-torque inputs that give the same accelerations (by linearity)."""
    dyn = SpatialDynamics(sc)
    model, lay = dyn.spatial_model, dyn.layout
    y = data.draw(states(lay, model.omega))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31 - 1)))
    n, nv = lay.n, lay.nv
    force = rng.uniform(-1, 1, (n, 3))
    point = rng.uniform(-2, 2, (n, 3))

    def points(yy):
        C, H, _ = sm.positions(model, yy)
        return H + np.einsum("kab,kb->ka", C, point), np.einsum("kab,kb->ka", C, force)

    _, F = points(y)
    h = 1e-6
    Q = np.array([np.sum(F * (points(_perturbed(lay, y, j, h))[0]
                              - points(_perturbed(lay, y, j, -h))[0])) / (2 * h)
                  for j in range(nv)])
    base = dyn.rhs(0.0, y)[lay.nq:]
    da = dyn.rhs(0.0, y, body_force=force, force_point=point)[lay.nq:] - base
    cols = []
    for j in range(nv):
        bt, ht = np.zeros((n, 3)), np.zeros(nv - 3)
        if j < 3:
            bt[0, j] = 1.0
        else:
            ht[j - 3] = 1.0
        cols.append(dyn.rhs(0.0, y, bt, ht)[lay.nq:] - base)
    u = np.linalg.solve(np.array(cols).T, da)
    np.testing.assert_allclose(u, Q, rtol=1e-5, atol=1e-6 * np.max(np.abs(Q)) + 1e-9)


def test_the_net_force_leaves_the_composite_mass_centre_on_its_orbit(hub):
    dyn = SpatialDynamics(hub)
    model = dyn.spatial_model
    n = hub.n_bodies
    force = np.ones((n, 3)) * 0.3
    wr = np.concatenate([np.zeros((n, 3)), force, np.ones((n, 3))], axis=1)
    data = sm.evaluate(model, dyn.initial_state(), wr)
    assert np.linalg.norm(sm.base_acceleration(model, data)) < 1e-15 * 0.3 * n


def test_the_planar_route_drops_out_of_plane_forces_with_one_warning(table1):
    from chainsat.dynamics import loads

    loads._warned.discard("planar-force")
    dyn = dynamics_of(table1)
    n = table1.n_bodies
    force = np.zeros((n, 3))
    force[1] = [0.0, 0.1, 0.2]
    y = np.zeros(2 * n)
    with pytest.warns(ChainsatWarning, match="out-of-plane part on"):
        a = dyn.rhs(0.0, y, body_force=force)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ChainsatWarning)
        b = dyn.rhs(0.0, y, body_force=force)
    force[1, 2] = 0.0
    np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(dyn.rhs(0.0, y, body_force=force), a, rtol=1e-14)
    with pytest.raises(chainsat.ModelError, match="force_point"):
        dyn.rhs(0.0, y, force_point=np.zeros((n, 3)))
    with pytest.raises(chainsat.ModelError, match="body_force"):
        SpatialDynamics(table1).rhs(0.0, SpatialDynamics(table1).initial_state(),
                                    body_force=np.zeros((n, 2)))

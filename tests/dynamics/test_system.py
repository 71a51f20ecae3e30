"""One dynamics interface: the planar routes and the three-dimensional recursion behind it.

Planar motion is an exact solution of the three-dimensional equations, so every quantity the
interface gives for a planar chain (right-hand side, energy, hinge loads, linearization) must
equal what the three-dimensional route gives on the mapped state. The two are written
independently (the paper's Lagrange form in absolute angles against the articulated-body
recursion in the orbiting frame).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import chainsat
from chainsat.dynamics.system import PlanarDynamics, SpatialDynamics, dynamics_of
from chainsat.simulation import OutputTimes
from tests.strategies import chains


def _planar_state(sc, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    n, omega = sc.n_bodies, sc.orbit.rate
    return np.concatenate([rng.uniform(-1.0, 1.0, n), rng.uniform(-2.0, 2.0, n) * omega])


def test_dynamics_of_picks_the_kind_the_spacecraft_needs(table1):
    assert isinstance(dynamics_of(table1), PlanarDynamics)
    assert isinstance(dynamics_of(table1, spatial=True), SpatialDynamics)
    gimbal = chainsat.load("examples/hub_gimbal.toml")
    assert isinstance(dynamics_of(gimbal), SpatialDynamics)
    with pytest.raises(chainsat.ModelError, match="model"):
        dynamics_of(gimbal, model="paper")


@settings(max_examples=25, deadline=None)
@given(sc=chains(min_bodies=1, max_bodies=5), seed=st.integers(0, 2**31 - 1))
def test_planar_state_maps_onto_the_three_dimensional_layout(sc, seed):
    planar = PlanarDynamics(sc)
    y = _planar_state(sc, seed)
    n = sc.n_bodies
    phi = np.diff(y[:n], prepend=0.0)
    dphi = np.diff(y[n:], prepend=0.0)
    np.testing.assert_allclose(planar.spatial_states(y), planar.layout.from_planar(phi, dphi),
                               rtol=0, atol=1e-14)


@settings(max_examples=25, deadline=None)
@given(sc=chains(min_bodies=1, max_bodies=5), seed=st.integers(0, 2**31 - 1))
def test_planar_rhs_energy_and_hinge_loads_equal_the_three_dimensional_route(sc, seed):
    planar, spatial = PlanarDynamics(sc), SpatialDynamics(sc)
    n, omega = sc.n_bodies, sc.orbit.rate
    rng = np.random.default_rng(seed)
    y = _planar_state(sc, seed)
    scale = omega**2 * (np.max(sc.arrays.I33)
                        + np.sum(sc.arrays.m) * (np.sum(np.abs(sc.arrays.l)) + 1.0) ** 2)
    body_t = rng.uniform(-1, 1, n) * scale
    hinge_t = rng.uniform(-1, 1, n - 1) * scale
    body3 = np.zeros((n, 3))
    body3[:, 2] = body_t

    dy = planar.rhs(0.0, y, body_t, hinge_t)
    y3 = planar.spatial_states(y)
    dy3 = spatial.rhs(0.0, y3, body3, hinge_t)
    lay = spatial.layout
    accel3 = dy3[lay.nq:]
    # the speeds' derivatives: B0's about its axis 3, then each hinge's relative one
    ddtheta = dy[n:]
    expected = np.concatenate([[0.0, 0.0, ddtheta[0]], np.diff(ddtheta)])
    tol = 1e-9 * max(np.max(np.abs(expected)), omega**2)
    np.testing.assert_allclose(accel3, expected, rtol=0, atol=tol)

    # the two Jacobi integrals may differ by a constant: compare them between two states
    y_other = _planar_state(sc, seed + 1)
    ys = np.vstack([y, y_other])
    h, h3 = planar.energy(ys), spatial.energy(planar.spatial_states(ys))
    np.testing.assert_allclose(h[1] - h[0], h3[1] - h3[0], rtol=0, atol=1e-9 * scale)

    if n > 1:
        loads = planar.hinge_loads(y[None, :], body_t[None, :], hinge_t[None, :])
        # about the revolute axis the torque is what was applied (no springs here)
        np.testing.assert_allclose(loads.torque[0, :, 2], hinge_t, rtol=1e-9,
                                   atol=1e-9 * scale)
        assert loads.hinge_names == [f"B{k - 1}-B{k}" for k in range(1, n)]


def test_planar_hinge_forces_by_newton_euler_equal_the_interface_loads(table1):
    """The planar result's Newton-Euler forces (t1, t2 in F_t) rotated into B_n components are
    the in-plane part of the three-dimensional loads; the out-of-plane force is zero."""
    import dataclasses

    sprung = dataclasses.replace(table1, hinges=tuple(
        chainsat.Hinge(stiffness=2e-4 * (k + 1), damping=1e-3) for k in range(4)))
    res = chainsat.simulate(sprung, OutputTimes(0.5, 40))
    loads = res.hinge_loads()
    F = res.hinge_force_newton_euler  # (nt, N, 2), F_t components
    theta = res.phi_abs[:, 1:]
    c, s = np.cos(theta), np.sin(theta)
    in_body = np.stack([c * F[..., 0] + s * F[..., 1], -s * F[..., 0] + c * F[..., 1]], -1)
    scale = np.max(np.abs(F))
    np.testing.assert_allclose(loads.force[..., :2], in_body, rtol=0, atol=1e-8 * scale)
    assert np.max(np.abs(loads.force[..., 2])) <= 1e-12 * scale
    # about the revolute axis: springs, dampers and inputs (here springs and dampers)
    springs = res.spring_damper_torque
    assert np.max(np.abs(springs)) > 0.0
    np.testing.assert_allclose(loads.torque[..., 2], springs, rtol=0,
                               atol=1e-9 * np.max(np.abs(springs)))


def test_one_result_interface_for_both_kinds(table1):
    """A planar chain run planar and run in three dimensions gives the same view."""
    planar = chainsat.simulate(table1, OutputTimes(1, 50))
    spatial = chainsat.simulate(table1, OutputTimes(1, 50), spatial=True)
    assert isinstance(planar, chainsat.SimulationResult)
    assert isinstance(spatial, chainsat.SimulationResult)
    assert not planar.is_spatial and spatial.is_spatial
    np.testing.assert_allclose(planar.euler_deg, spatial.euler_deg, rtol=0, atol=1e-7)
    np.testing.assert_allclose(planar.omega_body, spatial.omega_body, rtol=0,
                               atol=1e-9 * table1.orbit.rate)
    np.testing.assert_allclose(planar.hinge_coordinates, spatial.hinge_coordinates, atol=1e-9)
    h, h3 = planar.jacobi(), spatial.jacobi()
    np.testing.assert_allclose(h - h[0], h3 - h3[0], rtol=0,
                               atol=1e-6 * np.max(np.abs(h - planar.jacobi_reference)))
    F, F3 = planar.hinge_loads().force, spatial.hinge_loads().force
    np.testing.assert_allclose(F, F3, rtol=0, atol=1e-6 * np.max(np.abs(F)))
    assert planar.hinge_names == spatial.hinge_names


def test_linearization_through_the_interface_contains_the_planar_modes(table1):
    """The planar frequencies are the pitch modes of the three-dimensional linearization."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        planar = dynamics_of(table1).linearize(warn=False).modes()
        spatial = dynamics_of(table1, spatial=True).linearize(warn=False).modes()
    pitch = np.sort(np.asarray(spatial.cycles_per_orbit)[np.asarray(spatial.labels) == "pitch"])
    np.testing.assert_allclose(pitch, np.sort(planar.cycles_per_orbit), rtol=1e-7)


@pytest.mark.parametrize("spatial", [False, True])
def test_symbolic_equations_vanish_on_the_numeric_right_hand_side(table1, spatial):
    """The CasADi equations that maneuvers use hold at the accelerations rhs() gives."""
    pytest.importorskip("casadi")
    dyn = dynamics_of(table1, spatial=spatial)
    nlp = dyn.symbolic()
    rng = np.random.default_rng(7)
    n, omega = table1.n_bodies, table1.orbit.rate
    y = _planar_state(table1, 3)
    if spatial:
        y = PlanarDynamics(table1).spatial_states(y)
        u = rng.uniform(-1e-4, 1e-4, nlp.n_u)
        dy = dyn.rhs(0.0, y, u[:3 * n].reshape(n, 3), u[3 * n:])
        q, v, a = y[:nlp.n_q], y[nlp.n_q:], dy[nlp.n_q:]
        size = np.max(np.abs(a))
    else:
        u = rng.uniform(-1e-4, 1e-4, nlp.n_u)
        dy = dyn.rhs(0.0, y, u[:n], u[n:])
        # NLPDynamics takes relative angles and rates
        q, v, a = np.diff(y[:n], prepend=0.0), np.diff(y[n:], prepend=0.0), np.diff(
            dy[n:], prepend=0.0)
        size = np.max(np.abs(nlp.residual_scale)) * np.max(np.abs(dy[n:]))
    r = np.asarray(nlp.residual(q, v, a, u)).ravel()
    assert size > 0.0 and omega > 0.0
    assert np.max(np.abs(r)) <= 1e-9 * size


def test_bad_states_and_torques_are_one_line_errors(table1):
    gimbal = chainsat.load("examples/boom_gimbal.toml")
    spatial, planar = dynamics_of(gimbal), dynamics_of(table1)
    y3, y = spatial.initial_state(), planar.initial_state()
    cases = [(lambda: spatial.rhs(0.0, y3[:3]), "y"),
             (lambda: spatial.rhs(0.0, y3, np.zeros(3)), "body_torque"),
             (lambda: spatial.rhs(0.0, y3, None, np.zeros(2)), "hinge_torque"),
             (lambda: planar.rhs(0.0, y[:4]), "y"),
             (lambda: planar.rhs(0.0, y, np.zeros(3)), "body_torque"),
             (lambda: planar.rhs(0.0, y, None, np.zeros(2)), "hinge_torque")]
    for call, name in cases:
        with pytest.raises(chainsat.ModelError) as err:
            call()
        assert str(err.value).startswith(name + " = ") and "\n" not in str(err.value)


def test_planar_rhs_compiled_equals_the_python_route(table1):
    """The interface's compiled O(N) kernel against the Lagrange route in numpy."""
    dyn = PlanarDynamics(table1)
    y = _planar_state(table1, 5)
    rng = np.random.default_rng(5)
    bt, ht = rng.uniform(-1e-5, 1e-5, 5), rng.uniform(-1e-5, 1e-5, 4)
    fast = dyn.rhs(0.0, y, bt, ht)
    slow = np.concatenate([y[5:], dyn.system.accel(y[:5], y[5:], bt, np.r_[0.0, ht])])
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-12 * np.max(np.abs(slow)))


def test_wrong_state_lengths_are_refused_everywhere(table1):
    """energy and hinge_loads read the states through compiled kernels: a short state must be
    refused, not read past its end."""
    gimbal = chainsat.load("examples/boom_gimbal.toml")
    for dyn in (dynamics_of(gimbal), dynamics_of(table1), dynamics_of(gimbal, "linear")):
        short = dyn.initial_state()[:-1]
        for call in (dyn.energy, dyn.hinge_loads, dyn.spatial_states):
            with pytest.raises(chainsat.ModelError, match=r"^y = "):
                call(short)


def test_the_planar_model_refuses_what_it_cannot_represent():
    for name, why in (("boom_gimbal", "not revolute about t3"), ("two_wing_hub", "tree")):
        sc = chainsat.load(f"examples/{name}.toml")
        with pytest.raises(chainsat.ModelError, match=why):
            dynamics_of(sc, spatial=False)


def _gimbal_on(orbit_changes: dict, model: str = "exact"):
    import dataclasses

    sc = chainsat.load("examples/hub_gimbal.toml")
    sc = dataclasses.replace(sc, orbit=dataclasses.replace(sc.orbit, **orbit_changes))
    hub, instrument = sc.bodies
    d = (hub.l[0] + instrument.c[0]) * (1.0 - instrument.mass / sc.total_mass)
    return sc, instrument.mass, d


def test_hinge_loads_follow_the_eccentric_orbit_and_the_inverse_square_field():
    """At rest on the local vertical the gimbal holds the instrument (mass m, its mass centre
    d from the composite one) against the field and the frame's rotation:

    - eccentric orbit at perigee, second-order field: m d (2 mu / r_p^3 + nu'^2), with the
      frame's rate nu' = h / r_p^2 and h = sqrt(mu a (1 - e^2));
    - circular orbit, inverse-square field: m (Omega^2 d + mu / R^2 - mu / (R + d)^2).
    """
    sc, m, d = _gimbal_on({"eccentricity": 0.2})
    dyn = dynamics_of(sc)
    mu = sc.orbit.planet.mu
    r_p = sc.orbit.planet.radius + sc.orbit.value * 1e3  # the file's altitude is perigee's
    a = r_p / (1.0 - 0.2)
    nu_dot = np.sqrt(mu * a * (1.0 - 0.2**2)) / r_p**2
    F = dyn.hinge_loads(dyn.initial_state(), t=0.0).force[0, 0]
    assert np.linalg.norm(F) == pytest.approx(m * d * (2.0 * mu / r_p**3 + nu_dot**2),
                                              rel=1e-9)
    with pytest.raises(chainsat.ModelError, match="times"):
        dyn.hinge_loads(dyn.initial_state())

    sc, m, d = _gimbal_on({})
    dyn = dynamics_of(sc, "inverse-square")
    R, omega = sc.orbit.radius, sc.orbit.rate
    F = dyn.hinge_loads(dyn.initial_state(), t=0.0).force[0, 0]
    expected = m * (omega**2 * d + mu / R**2 - mu / (R + d) ** 2)
    assert np.linalg.norm(F) == pytest.approx(expected, rel=1e-6)


def test_callable_torques_are_recorded_and_load_the_hinges():
    gimbal = chainsat.load("examples/boom_gimbal.toml")
    torque = np.full(5, 1e-4)
    const = chainsat.simulate(gimbal, OutputTimes(0.1, 40), inputs=chainsat.Inputs(None, torque))
    func = chainsat.simulate(gimbal, OutputTimes(0.1, 40),
                             inputs=chainsat.Inputs(None, lambda t, y: torque))
    T, Tf = const.hinge_loads().torque, func.hinge_loads().torque
    np.testing.assert_allclose(Tf, T, rtol=0, atol=1e-9 * np.max(np.abs(T)))
    assert func.to_xarray()["hinge_torque"].dims == ("time", "hinge_dof")
    with pytest.raises(chainsat.ModelError, match=r"hinge_torque\(t, y\)"):
        chainsat.simulate(gimbal, 0.1, inputs=chainsat.Inputs(None, lambda t, y: np.ones(2)))
    with pytest.raises(chainsat.ModelError, match="finite"):
        chainsat.simulate(gimbal, 0.1, inputs=chainsat.Inputs(None, lambda t, y: torque * np.nan))


def test_a_run_from_a_state_vector_keeps_that_state_in_its_model(table1):
    gimbal = chainsat.load("examples/boom_gimbal.toml")
    y = dynamics_of(gimbal).initial_state()
    y[12] += 1e-4  # a rate of the hub
    res = chainsat.simulate(gimbal, 0.05, initial=y)
    np.testing.assert_allclose(dynamics_of(res.spacecraft).initial_state(), y, atol=1e-12)
    # each dynamics' own state vector is a valid start: planar [phi_0p, rates], linear z
    planar = dynamics_of(table1)
    again = chainsat.simulate(table1, 0.2, initial=planar.initial_state())
    np.testing.assert_allclose(again.phi_abs, chainsat.simulate(table1, 0.2).phi_abs, atol=1e-12)
    linear = dynamics_of(gimbal, "linear")
    z = linear.initial_state()
    np.testing.assert_allclose(chainsat.simulate(gimbal, 0.2, "linear", initial=z).y,
                               chainsat.simulate(gimbal, 0.2, "linear").y, atol=1e-12)


def test_an_in_plane_three_dimensional_start_runs_planar(tmp_path):
    """Quaternions about t3 only are a planar state: the planar and 3-D runs must agree."""
    import math

    half = [math.radians(2.0) / 2, math.radians(4.0) / 2]
    text = ("name = \"inplane\"\n[orbit]\naltitude_km = 500.0\n"
            "[[body]]\nname = \"hub\"\nmass_kg = 100.0\ninertia_kg_m2 = [10.0, 20.0, 25.0]\n"
            "l_m = [1.0, 0.0, 0.0]\n[[body]]\nname = \"arm\"\nmass_kg = 10.0\n"
            "inertia_kg_m2 = [1.0, 2.0, 2.5]\nc_m = [1.0, 0.0, 0.0]\n[[hinge]]\n[initial]\n"
            f"quaternion = [[{math.cos(half[0])}, 0, 0, {math.sin(half[0])}], "
            f"[{math.cos(half[1])}, 0, 0, {math.sin(half[1])}]]\n"
            "omega_rad_s = [[0, 0, 0], [0, 0, 0]]\n")
    path = tmp_path / "inplane.toml"
    path.write_text(text)
    sc = chainsat.load(path)
    assert not sc.needs_3d
    planar = chainsat.simulate(sc, OutputTimes(0.5, 40))
    np.testing.assert_allclose(planar.phi_abs_deg[0], [2.0, 4.0], atol=1e-12)
    spatial = chainsat.simulate(sc, OutputTimes(0.5, 40), spatial=True)
    np.testing.assert_allclose(planar.euler_deg, spatial.euler_deg, atol=1e-7)


def test_an_eccentric_run_writes_its_hinge_loads(tmp_path):
    """The result's hinge loads use its own sample times (the frame moves on an ellipse)."""
    sc, _, _ = _gimbal_on({"eccentricity": 0.2})
    res = chainsat.simulate(sc, OutputTimes(0.05, 40))
    res.to_netcdf(tmp_path / "ecc.nc")
    loads = res.hinge_loads()
    dyn = dynamics_of(sc)
    np.testing.assert_allclose(loads.force[-1], dyn.hinge_loads(res.y[-1], t=res.t[-1]).force[0])


def test_public_rhs_takes_each_call_s_torques_and_forgets_them(table1):
    from chainsat.dynamics import spatial_model as smod

    dyn = dynamics_of(table1, spatial=True)
    model = dyn.spatial_model
    rng = np.random.default_rng(5)
    y = model.layout.normalize(dyn.initial_state() + rng.normal(size=dyn.size) * 1e-2)
    bt = rng.normal(size=(table1.n_bodies, 3)) * 1e-3
    ht = rng.normal(size=model.layout.nv - 3) * 1e-3
    free = dyn.rhs(0.0, y)
    loaded = dyn.rhs(0.0, y, bt, ht)
    # the checked, allocating entry of the kernel (its own inputs' copies) says the same
    np.testing.assert_array_equal(free, smod.rhs(model, y))
    np.testing.assert_array_equal(loaded, smod.rhs(model, y, bt, ht))
    np.testing.assert_array_equal(dyn.rhs(0.0, y), free)  # no torque left in the buffers
    np.testing.assert_array_equal(dyn.rhs(0.0, list(y), bt.tolist(), list(ht)), loaded)
    np.testing.assert_array_equal(dyn.rhs(0.0, y, bt[None], ht[None]), loaded)  # per sample
    assert free is not dyn.rhs(0.0, y)  # a fresh array each call
    with pytest.raises(chainsat.ModelError, match="body_torque"):
        dyn.rhs(0.0, y, bt[:, :2], ht)

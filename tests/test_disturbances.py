"""The disturbance-torque budget with the chain held at its equilibrium.

References: the holding torques put back into the equations with the loads leave the chain
at rest (the second route, by the recursion); a force on a wing against its lever arm about
the hinge (statics, the composite mass centre held); the gravity-gradient torque of a tilted
rigid body (Eq. 8 in closed form); the momentum of a constant torque over an orbit.
"""

from __future__ import annotations

import numpy as np
import pytest

import chainsat
from chainsat.disturbances import disturbances, gravity_gradient_loads
from chainsat.dynamics import spatial_linear as sl
from chainsat.dynamics import spatial_model as sm
from chainsat.dynamics.system import SpatialDynamics
from chainsat.model import Body, Orbit, Spacecraft
from tests.strategies import ROOT

SPO = 8  # samples per orbit: nothing here depends on the time resolution


@pytest.fixture(scope="module")
def hub():
    return chainsat.load(ROOT / "examples" / "two_wing_hub.toml")


def _random_loads(sc, nt, seed=0):
    rng = np.random.default_rng(seed)
    n = sc.n_bodies
    w = np.zeros((nt, n, 9))
    w[..., 0:3] = rng.uniform(-1, 1, (nt, n, 3)) * 1e-4
    w[..., 3:6] = rng.uniform(-1, 1, (nt, n, 3)) * 1e-4
    w[..., 6:9] = rng.uniform(-3, 3, (nt, n, 3))
    return w


def test_holding_torques_put_back_with_the_loads_keep_the_chain_at_rest(hub):
    nt = SPO + 1
    w = _random_loads(hub, nt)
    budget = disturbances(hub, orbits=1, samples_per_orbit=SPO, loads={"aerodynamic": w})
    s = budget.sources.index("aerodynamic")
    dyn = SpatialDynamics(hub)
    y_eq, _ = sl.equilibrium(dyn.spatial_model)
    nq = dyn.layout.nq
    base = dyn.rhs(0.0, y_eq)[nq:]
    for i in (0, 3, nt - 1):
        couple = w[i, :, 0:3].copy()
        # the bus holds B0 with the negative of the torque about the composite mass centre
        # (B0 is not turned at this equilibrium: F_t and B0 components agree)
        couple[0] -= budget.torque[s, i]
        acc = dyn.rhs(0.0, y_eq, couple, budget.hinge_dof_torque[s, i], w[i, :, 3:6],
                      w[i, :, 6:9])[nq:]
        np.testing.assert_allclose(acc, base, rtol=0, atol=1e-12 * np.max(np.abs(acc - base)
                                                                          + 1e-3))
        free = dyn.rhs(0.0, y_eq, w[i, :, 0:3], None, w[i, :, 3:6], w[i, :, 6:9])[nq:]
        assert np.max(np.abs(free - base)) > 1e-9  # the loads alone do move it


def test_a_force_on_a_wing_is_held_by_its_lever_arm_about_the_hinge(hub):
    """Q = t3 . [(P - O) x F - (m_sub / m)(G_sub - O) x F]: the force at P less its share at
    the wing's mass centre (the composite mass centre held)."""
    nt = SPO + 1
    n, k = hub.n_bodies, hub.body_names.index("wing_up")
    w = np.zeros((nt, n, 9))
    F = np.array([0.0, 2e-3, 0.0])
    w[:, k, 3:6] = F
    w[:, k, 6:9] = [3.5, 0.5, 0.0]
    budget = disturbances(hub, orbits=1, samples_per_orbit=SPO, loads={"aerodynamic": w})
    s = budget.sources.index("aerodynamic")
    dyn = SpatialDynamics(hub)
    y_eq, _ = sl.equilibrium(dyn.spatial_model)
    _, H, G = sm.positions(dyn.spatial_model, y_eq)
    m = sum(b.mass for b in hub.bodies)
    O, P = H[k], H[k] + [3.5, 0.5, 0.0]
    Q = np.cross(P - O, F)[2] - hub.bodies[k].mass / m * np.cross(G[k] - O, F)[2]
    np.testing.assert_allclose(budget.hinge_dof_torque[s, :, k - 1], -Q, rtol=1e-12)
    np.testing.assert_allclose(budget.hinge_torque[s, :, k - 1], abs(Q), rtol=1e-12)
    # the torque about the composite mass centre is P x F; the other wing carries its share
    # of the net force at its mass centre, the boom's share lies along its arm
    np.testing.assert_allclose(budget.torque[s, 0], np.cross(P, F), rtol=1e-12)
    j = hub.body_names.index("wing_down")
    Qj = -hub.bodies[j].mass / m * np.cross(G[j] - H[j], F)[2]
    np.testing.assert_allclose(budget.hinge_dof_torque[s, :, j - 1], -Qj, rtol=1e-12)
    assert np.all(budget.hinge_torque[s, :, 2] < 1e-15)


def test_gravity_gradient_at_the_equilibrium_needs_no_holding(hub):
    budget = disturbances(hub, orbits=1, samples_per_orbit=SPO)
    assert budget.sources == ("gravity_gradient",)
    assert np.max(budget.hinge_torque) < 1e-15


def test_gravity_gradient_torque_of_a_tilted_body_is_eq_8():
    """A rigid body pitched by a about t3: 3 Omega^2 t1 x I t1 = 1.5 Omega^2 (I11 - I22)
    sin 2a along t3 (restoring the axis of least inertia to the vertical)."""
    omega, a = 1.1e-3, 0.3
    sc = Spacecraft((Body("B0", 100.0, (40.0, 90.0, 110.0)),), (), Orbit.from_rate(omega))
    y = np.zeros(SpatialDynamics(sc).layout.size)
    y[0], y[3] = np.cos(a / 2), np.sin(a / 2)
    w = gravity_gradient_loads(sc, y)
    couple_ft = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0],
                          [0, 0, 1]]) @ w[0, 0, 0:3]
    np.testing.assert_allclose(couple_ft, [0, 0, 1.5 * omega**2 * (40 - 90) * np.sin(2 * a)],
                               rtol=1e-12, atol=1e-20)
    np.testing.assert_allclose(w[0, 0, 3:6], 0.0, atol=1e-20)


def test_momentum_over_an_orbit_of_constant_torques_in_the_orbiting_frame(hub):
    """A torque fixed in F_t along t3 accumulates T times the period; along t1 it turns with
    the frame and averages out over the orbit."""
    nt = 4 * 64 + 1
    n = hub.n_bodies
    budgets = []
    for axis in (2, 0):
        w = np.zeros((nt, n, 9))
        w[:, 0, axis] = 1e-3
        budgets.append(disturbances(hub, orbits=4, samples_per_orbit=64,
                                         loads={"magnetic": w}))
    period = 2 * np.pi / hub.orbit.rate
    along_t3, along_t1 = (b.momentum[b.sources.index("magnetic")] for b in budgets)
    np.testing.assert_allclose(along_t3, 1e-3 * period, rtol=1e-12)
    assert along_t1 < 1e-3 * period * 1e-3
    st = budgets[0].stats("magnetic")
    assert st["torque_N_m"] == pytest.approx({"peak": 1e-3, "rms": 1e-3, "mean": 1e-3})


def test_the_result_views_and_bad_input(hub, tmp_path):
    b = disturbances(hub, orbits=1, samples_per_orbit=SPO,
                          loads={"solar_pressure": _random_loads(hub, SPO + 1)})
    assert repr(b).startswith("DisturbanceBudget(two_wing_hub, held, 1 orbits")
    assert "<table" in b._repr_html_()
    ds = b.to_xarray()
    assert ds["torque"].attrs["units"] == "N m" and list(ds.source) == list(b.sources)
    df = b.to_pandas()
    assert len(df) == SPO + 1 and "solar_pressure.hinge[hub-wing_up]_N_m" in df
    d = b.to_dict()
    assert set(d["sources"]) == {"gravity_gradient", "solar_pressure"}
    assert set(d["sources"]["solar_pressure"]["hinges"]) == set(b.hinge_names)
    b.plot(tmp_path / "budget.png")
    assert (tmp_path / "budget.png").stat().st_size > 0
    with pytest.raises(chainsat.ModelError, match="loads"):
        disturbances(hub, loads={"wind": np.zeros(1)})
    with pytest.raises(chainsat.ModelError, match=r"loads\[magnetic\]"):
        disturbances(hub, loads={"magnetic": np.zeros((3, 4, 9))})
    with pytest.raises(chainsat.ModelError, match="orbits"):
        disturbances(hub, orbits=0)
    with pytest.raises(chainsat.ModelError, match="attitude"):
        disturbances(hub, attitude="tumbling")
    with pytest.raises(chainsat.ModelError, match="loads"):
        disturbances(hub, attitude="free", loads={"magnetic": np.zeros((3, 4, 9))})


def test_the_drag_torque_of_one_offset_ram_plate_is_the_closed_form(tmp_path):
    """One rigid body, one ram-facing plate at d along t1: with a non-rotating atmosphere on
    a circular orbit the plate meets the air at the orbital speed v plus Omega d (the body
    turns with F_t), so the drag is 0.5 rho u^2 C_D A against t2, u = v + Omega d, and its
    torque -d 0.5 rho u^2 C_D A about t3."""
    from chainsat.environment import environment_samples

    text = """name = "plate"
[orbit]
altitude_km = 450.0
epoch = "2027-03-20T12:00:00Z"
[environment]
atmosphere = "exponential"
atmosphere_rotates = false
[[body]]
name = "B0"
mass_kg = 50.0
inertia_kg_m2 = [5.0, 6.0, 7.0]
[[surface]]
body = "B0"
area_m2 = 2.0
normal = [0.0, 1.0, 0.0]
center_m = [0.3, 0.0, 0.0]
drag_coefficient = 2.2
"""
    sc = chainsat.loads(text)
    b = disturbances(sc, orbits=1, samples_per_orbit=SPO)
    assert b.sources == ("gravity_gradient", "aerodynamic")
    samples = environment_samples(sc, b.t)
    v = np.linalg.norm(samples.wind, axis=1)
    np.testing.assert_allclose(v, np.sqrt(sc.orbit.planet.mu / sc.orbit.radius), rtol=1e-9)
    u = v + sc.orbit.rate * 0.3
    expected = -0.3 * 0.5 * samples.density * u**2 * 2.2 * 2.0
    s = b.sources.index("aerodynamic")
    np.testing.assert_allclose(b.torque[s, :, 2], expected, rtol=1e-9)
    np.testing.assert_allclose(b.torque[s, :, :2], 0.0, atol=1e-15 * np.max(np.abs(expected)))


def test_the_command_prints_writes_and_refuses(tmp_path, capsys):
    import json

    from chainsat.cli import main

    out, png = tmp_path / "b.nc", tmp_path / "b.png"
    assert main(["disturbances", "smallsat_arrays", "--orbits", "0.25",
                 "--samples-per-orbit", "16", "--json", "--out", str(out),
                 "--plot", str(png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["sources"]) == {"gravity_gradient", "aerodynamic", "solar_pressure",
                                   "magnetic"}
    aero = doc["sources"]["aerodynamic"]
    assert set(aero) == {"torque_N_m", "bodies", "hinges", "momentum_N_m_s"}
    assert set(aero["torque_N_m"]) == {"peak", "rms", "mean"}
    assert aero["momentum_N_m_s"] is None  # a quarter orbit has no whole orbit
    assert out.stat().st_size > 0 and png.stat().st_size > 0
    assert main(["disturbances", "smallsat_arrays", "--plot", str(tmp_path / "x.nope")]) == 2
    assert "--plot" in capsys.readouterr().err
    assert main(["disturbances", "smallsat_arrays", "--orbits", "0"]) == 2


@pytest.fixture(scope="module")
def free_run():
    """The free budget of smallsat_arrays over 0.05 orbit, and the same run's states."""
    sc = chainsat.load(chainsat.examples.path("smallsat_arrays"))
    free = disturbances(sc, orbits=0.05, samples_per_orbit=2000, attitude="free")
    res = chainsat.simulation.spatial.simulate_spatial(
        sc, chainsat.OutputTimes(0.05, 2000), progress=False, environment=True)
    return sc, free, res


def test_free_budget_torques_are_the_rate_of_the_angular_momentum(free_run):
    """Moving freely with the loads in the loop, the sum of the sources' torques about the
    composite mass centre is the inertial rate of the system's angular momentum about it
    (Euler's law for the whole), the momentum from the sampled states and differenced in
    time."""
    from chainsat.dynamics import articulated as ab

    sc, free, res = free_run
    assert free.attitude == "free" and len(free.sources) == 4
    model = SpatialDynamics(sc).spatial_model
    W = model.omega
    t3 = np.array([0.0, 0.0, 1.0])
    m = model.props[:, ab.P_M]
    data = model.create_data(float)
    H = []
    for y in res.y:
        ab.kinematics(model.ints, model.props, W, y, data.ws, data.tmp)
        ws = data.ws
        Ic = ws[:, ab.W_IC:ab.W_IC + 9].reshape(-1, 3, 3)
        w_in = ws[:, ab.W_W:ab.W_W + 3] + W * t3
        G = ws[:, ab.W_G:ab.W_G + 3]
        u = ws[:, ab.W_VG:ab.W_VG + 3] + W * np.cross(t3, G)
        H.append(np.einsum("kab,kb->a", Ic, w_in) + np.sum(m[:, None] * np.cross(G, u), 0))
    H = np.array(H)
    dt = res.t[1] - res.t[0]
    dH = (H[2:] - H[:-2]) / (2 * dt) + W * np.cross(t3, H[1:-1])
    total = free.torque.sum(axis=0)[1:-1]
    np.testing.assert_allclose(dH, total, rtol=0, atol=1e-3 * np.max(np.abs(total)))


def test_the_jacobi_integral_changes_by_the_work_of_the_environment(free_run):
    """h (conserved under gravity gradient and springs alone) changes at the power of the
    environment's loads, sum_j Q_j v_j: B0's generalized force is the loads' moment about
    the composite mass centre (B0 components), the hinges' the negated holding torques."""
    sc, free, res = free_run
    dyn = SpatialDynamics(sc)
    lay = dyn.layout
    h = dyn.energy(res.y)
    v = res.y[:, lay.nq:]
    power = np.zeros(len(res.t))
    C0 = np.array([sm.positions(dyn.spatial_model, y)[0][0] for y in res.y])
    for s in ("aerodynamic", "solar_pressure", "magnetic"):
        i = free.sources.index(s)
        q0 = np.einsum("tba,tb->ta", C0, free.torque[i])
        power += np.sum(q0 * v[:, :3], axis=1) - np.sum(free.hinge_dof_torque[i] * v[:, 3:],
                                                        axis=1)
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(res.t))])
    assert abs(work[-1]) > 1e3 * 1e-10 * abs(h[0])  # well above the integrator's error
    np.testing.assert_allclose(h - h[0], work, rtol=0, atol=2e-3 * np.max(np.abs(work)))


def test_a_run_with_the_environment_keeps_its_loads_in_its_hinge_loads(free_run):
    sc, _, res = free_run
    dyn = SpatialDynamics(sc)
    env = res.environment_loads
    assert env.shape == (len(res.t), sc.n_bodies, 9) and res.settings["environment"]
    i = [0, len(res.t) // 2, len(res.t) - 1]
    loads = res.hinge_loads()
    with_env = dyn.hinge_loads(res.y[i], env[i, :, 0:3], None, body_force=env[i, :, 3:6],
                               force_point=env[i, :, 6:9])
    np.testing.assert_allclose(loads.force[i], with_env.force, rtol=1e-12, atol=1e-18)
    bare = dyn.hinge_loads(res.y[i])
    assert np.max(np.abs(bare.force - with_env.force)) > 1e-3 * np.max(np.abs(env[..., 3:6]))


def test_a_run_takes_the_models_environment_by_default_or_says_why_not(tmp_path):
    from chainsat.simulation.options import Solver
    from chainsat.simulation.spatial import simulate_spatial

    sc = chainsat.load(chainsat.examples.path("smallsat_arrays"))
    on = simulate_spatial(sc, chainsat.OutputTimes(0.01, 400), progress=False)
    assert on.settings["environment"] and on.environment_loads is not None
    with pytest.warns(chainsat.ChainsatWarning, match="left out of this run: it needs the "
                                                      "compiled backend"):
        off = simulate_spatial(sc, chainsat.OutputTimes(0.01, 400), Solver(backend="scipy"),
                               progress=False)
    assert not off.settings["environment"] and off.environment_loads is None
    bare = simulate_spatial(sc, chainsat.OutputTimes(0.01, 400), progress=False,
                            environment=False)
    assert not bare.settings["environment"]


def test_importing_chainsat_does_not_load_numba_for_the_budget():
    import subprocess
    import sys

    code = "import sys, chainsat; chainsat.disturbances; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"

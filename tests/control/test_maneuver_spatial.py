"""Three-dimensional optimal maneuvers against independent values.

Closed forms (rigid-body rest-to-rest slews without gravity: a cubic angle about a principal
axis, the eigenaxis rotation of a spherical body), the planar optimizer on a planar chain,
the Gramian optimum of the three-dimensional linear model for small slews, the replay on the
simulator, and the work-energy balance (actuator work = change of the Jacobi integral).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from chainsat import rotations as rt
from chainsat.io.model_file import load
from tests.control.helpers import NO_GRAVITY_RATE, ROOT, chain, random_chain

pytest.importorskip("casadi")
from chainsat.control.gramian import min_energy_slew
from chainsat.control.maneuver import maneuver, maneuver_spatial

HUB_GIMBAL = ROOT / "examples" / "hub_gimbal.toml"


def _cubic_cost(inertia: float, angle: float, T: float) -> float:
    """min int u^2 dt of a rest-to-rest slew of a free rigid body about a principal axis:
    u = I theta'' with theta cubic, int (I angle (6 - 12 s) / T^2)^2 dt = 12 I^2 angle^2/T^3.

    The collocation represents the cubic angle exactly but not the quaternion (cos and sin of
    half of it), so the optimizer's value differs by its O(h^4) error: 3e-5 relative at six
    intervals here, hence the tolerances below."""
    return 12.0 * inertia**2 * angle**2 / T**3


@pytest.mark.parametrize(("key", "moment"), [("B0.pitch", 500.0), ("B0.yaw", 300.0)])
def test_principal_axis_slew_is_the_cubic(key, moment):
    sc = chain([100.0], [(300.0, 400.0, 500.0)], [(0.0, 0.0)], [(0.0, 0.0)], NO_GRAVITY_RATE)
    T, angle = 100.0, 1.2
    res = maneuver(sc, {key: angle}, T, intervals=6, spatial=True, actuators="B0")
    assert res.success
    assert res.objective_value == pytest.approx(_cubic_cost(moment, angle, T), rel=2e-4)
    s = res.t / T
    axis = {"B0.pitch": 2, "B0.yaw": 0}[key]
    torque = moment * angle * (6 - 12 * s) / T**2
    j = res.names.index(f"G_E[B0].{'xyz'[axis]}")
    assert np.allclose(res.u[:, j], torque, atol=1e-3 * abs(torque).max())
    others = [k for k in range(3) if k != j]
    assert np.abs(res.u[:, others]).max() < 1e-9 * abs(torque).max()


def test_eigenaxis_slew_of_a_spherical_body():
    inertia = 400.0
    sc = chain([100.0], [(inertia,) * 3], [(0.0, 0.0)], [(0.0, 0.0)], NO_GRAVITY_RATE)
    T, angle = 100.0, 2.5  # 143 deg: far from any small-angle regime
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    q_target = rt.axis_angle_quat(axis, angle)
    res = maneuver(sc, {"B0.quaternion": q_target}, T, intervals=6, actuators="B0")
    assert res.success
    assert res.objective_value == pytest.approx(_cubic_cost(inertia, angle, T), rel=2e-4)
    s = res.t / T
    sigma = 3 * s**2 - 2 * s**3
    expected = np.array([rt.axis_angle_quat(axis, angle * x) for x in sigma])
    assert np.allclose(res.q[:, :4], expected, atol=1e-4)
    assert res.max_norm_error < 2e-4  # the collocation's O(h^4) drift: 6e-5 at six intervals


def test_planar_geometry_gives_the_planar_maneuver():
    sc = random_chain(np.random.default_rng(3), 2, aligned=True)
    T = 0.1 * sc.orbit.period
    target = {"phi0": math.radians(20.0), "phi1": math.radians(-30.0)}
    planar = maneuver(sc, target, T, intervals=8)
    spatial = maneuver(sc, target, T, intervals=8, spatial=True,
                       actuators=["G_E[B0].z", "G_H[B0-B1].q1"])
    assert planar.success and spatial.success
    # to the quaternion's O(h^4) collocation error (the planar angles are exact cubics)
    assert spatial.objective_value == pytest.approx(planar.objective_value, rel=1e-5)
    assert np.allclose(spatial.u, planar.u, atol=1e-3 * np.abs(planar.u).max())
    assert np.allclose(spatial.q[:, 4], planar.phi[:, 1], atol=1e-4)


def test_small_slew_tends_to_the_gramian_optimum():
    from chainsat.dynamics.spatial_model import SpatialModel
    from chainsat.floquet import to_minimal
    from chainsat.linear import linearize

    sc = load(HUB_GIMBAL)
    T = 0.1 * sc.orbit.period
    small = math.radians(0.01)
    res = maneuver(sc, {"hub.roll": small, "hub.yaw": -small, "instrument.q2": small}, T,
                   intervals=10)
    lin = linearize(sc, warn=False)
    model = SpatialModel.from_spacecraft(sc)
    nv = model.layout.nv
    xT = to_minimal(model, lin.state_eq, res.target_state)[:nv]
    linear = min_energy_slew(lin, np.zeros(nv), xT, T, res.actuators)
    assert res.objective_value == pytest.approx(linear.cost, rel=1e-4)


@pytest.fixture(scope="module")
def slew():
    sc = load(HUB_GIMBAL)
    res = maneuver_spatial(sc, {"hub.roll": math.radians(30.0), "hub.yaw": math.radians(20.0),
                                "instrument.q1": math.radians(40.0)},
                           0.1 * sc.orbit.period, intervals=12, hinge_limits=math.radians(45))
    return res, res.replay()


def test_replay_reaches_the_target(slew):
    res, rep = slew
    assert res.success
    # independent check of the reported error: the replayed B0 attitude against the target
    # Euler angles as given
    q_end = np.asarray(rep.sim.y)[-1, :4]
    q_goal = rt.euler321_to_quat(0.0, math.radians(30.0), math.radians(20.0))
    err = math.degrees(2 * math.acos(min(1.0, abs(float(q_end @ q_goal)))))
    assert err == pytest.approx(rep.final_attitude_error_deg[0], abs=1e-6)
    # twelve intervals for a 30 deg slew: the collocation's O(h^4) error shows as hundredths
    # of a degree, and as a residual instrument rate (a tenth of a degree per maneuver time;
    # 24 intervals make it 17 times smaller)
    assert np.max(rep.final_attitude_error_deg) < 0.05
    assert np.max(np.abs(rep.final_hinge_error)) < math.radians(0.05)
    assert np.max(np.abs(rep.final_rate_error)) * res.duration < math.radians(0.2)
    # the limit binds: it holds at the nodes (bounds) and the midpoints (constraints); in
    # between, the interpolating cubic and the replay may pass it by the collocation error
    lim = math.radians(45)
    assert np.abs(res.q[:, 4:6]).max() <= lim * (1 + 1e-8)
    assert res.hinge_excursion()[0] == pytest.approx(lim, abs=math.radians(0.1))
    assert np.abs(np.asarray(rep.sim.hinge_coordinates)).max() <= lim + math.radians(0.1)


def test_actuator_work_is_the_change_of_the_jacobi_integral(slew):
    _, rep = slew
    jac = rep.sim.jacobi()
    work = rep.work()
    assert abs(work - (jac[-1] - jac[0])) <= 1e-4 * np.max(np.abs(jac - jac[0]))


def test_result_file_records_the_problem(slew, tmp_path):
    res, _ = slew
    ds = res.to_xarray(per_interval=2)
    assert np.allclose(ds["euler_deg_target"].sel(body="hub").values, [0.0, 30.0, 20.0],
                       atol=1e-9)
    assert np.allclose(ds["q_target"].values, res.q_target)
    assert ds.attrs["objective"] == "torque2"
    assert "hub_gimbal" in ds.attrs["spacecraft_toml"]
    assert np.allclose(ds["hinge_limit"].values, math.radians(45))


def test_bad_target_names_fail_in_one_line():
    from chainsat.errors import ModelError

    sc = load(HUB_GIMBAL)
    with pytest.raises(ModelError, match="instrument"):
        maneuver(sc, {"instrument.roll": 0.1}, 100.0)
    with pytest.raises(ModelError, match="unknown body"):
        maneuver(sc, {"nobody.roll": 0.1}, 100.0)


def test_cli_three_dimensional_maneuver(tmp_path, capsys):
    import json

    import xarray as xr

    from chainsat.cli import main

    out = tmp_path / "m.nc"
    code = main(["maneuver", str(HUB_GIMBAL), "--to",
                 "hub.roll=10deg,hub.yaw_deg=-5,instrument.q2=10deg", "--duration", "0.1orbit",
                 "--intervals", "8", "--hinge-limit", "30deg", "--tolerance", "1deg", "--json",
                 "--out", str(out)])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["success"] and doc["replay_within_tolerance"]
    assert np.allclose(doc["target_attitude_deg"], [0.0, 10.0, -5.0], atol=1e-9)
    assert np.allclose(doc["target_hinge_deg"], [0.0, 10.0], atol=1e-9)
    # the work is a trapezoid sum on the output samples: a percent here
    assert doc["replay_actuator_work_J"] == pytest.approx(doc["replay_jacobi_change_J"],
                                                          rel=1e-2)
    ds = xr.open_dataset(out)
    assert np.allclose(ds["euler_deg_target"].sel(body="hub").values, [0.0, 10.0, -5.0],
                       atol=1e-9)
    ds.close()
    # a quaternion target and a bad name
    q = rt.euler321_to_quat(0.0, math.radians(10.0), 0.0)
    code = main(["maneuver", str(HUB_GIMBAL), "--to", "hub.quaternion=" + ":".join(map(str, q)),
                 "--duration", "0.1orbit", "--intervals", "6", "--no-replay", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0
    assert np.allclose(doc["target_attitude_deg"], [0.0, 10.0, 0.0], atol=1e-9)
    for bad in ("hub.spin=1deg", "hub.roll=1", "hub.quaternion=1:0:0"):
        assert main(["maneuver", str(HUB_GIMBAL), "--to", bad, "--duration", "0.1orbit"]) == 2


def test_estimate_in_three_dimensions_against_closed_forms():
    from chainsat.control.estimate import estimate

    # slew of a free body about a principal axis: the Gramian optimum of the double
    # integrator is the cubic, int u^2 = 12 I^2 angle^2 / T^3, on both rows
    sc = chain([100.0], [(300.0, 400.0, 500.0)], [(0.0, 0.0)], [(0.0, 0.0)], NO_GRAVITY_RATE)
    T, angle = 100.0, 0.3
    est = estimate(sc, slew={"B0.yaw": angle}, duration=T, actuators="B0", intervals=6)
    (_, df), = est.cases
    u2 = df.loc["G_E[B0].x", "torque2_N2_m2_s"]
    # (the tables integrate by the trapezoid rule on 400 samples: 1e-5)
    assert u2["linear closed form"] == pytest.approx(_cubic_cost(300.0, angle, T), rel=1e-4)
    assert u2["exact optimizer"] == pytest.approx(_cubic_cost(300.0, angle, T), rel=1e-3)
    # hold of a body rolled by theta about t2, at rest in F_t: Euler's equations with the
    # inertial rate Omega t3 need u = Omega^2 t3 x I t3 - 3 Omega^2 t1 x I t1, both about
    # y: (1 + 3) Omega^2 (I3 - I1) sin(theta) cos(theta) (linear: theta for sin cos); an
    # external torque is cancelled one for one
    sc = chain([100.0], [(300.0, 400.0, 500.0)], [(0.0, 0.0)], [(0.0, 0.0)], 1.1e-3)
    th = math.radians(20.0)
    dist = np.array([[1e-3, 0.0, -2e-3]])
    est = estimate(sc, hold_attitude={"B0.roll": th}, duration=600.0, actuators="B0",
                   lqr_hold=False)
    (_, df), = est.cases
    w2 = 4 * 1.1e-3**2
    peak = df["peak_torque_N_m"]
    assert peak[("G_E[B0].y", "exact static")] == pytest.approx(
        w2 * 200.0 * math.sin(th) * math.cos(th), rel=1e-9)
    assert peak[("G_E[B0].y", "linear closed form")] == pytest.approx(w2 * 200.0 * th,
                                                                      rel=1e-9)
    est = estimate(sc, hold_torque=dist, duration=600.0, actuators="B0", lqr_hold=False)
    (_, df), = est.cases
    assert np.allclose(df.xs("exact static", level="method")["peak_torque_N_m"],
                       np.abs(dist[0]), rtol=1e-9)


def test_cli_estimate_three_dimensional(capsys):
    import json

    from chainsat.cli import main

    code = main(["estimate", str(HUB_GIMBAL), "--hold-torque", "hub.x=1e-4,hub.z=-2e-4",
                 "--duration", "0.05orbit", "--no-lqr", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0
    rows = {(r["actuator"], r["method"]): r["peak_torque_N_m"] for r in doc["rows"]}
    # the hub's own torques cancel a torque on the hub one for one
    assert rows[("G_E[hub].x", "exact static")] == pytest.approx(1e-4, rel=1e-9)
    assert rows[("G_E[hub].z", "linear closed form")] == pytest.approx(2e-4, rel=1e-9)
    assert main(["estimate", str(HUB_GIMBAL), "--hold-torque", "hub.w=1", "--duration",
                 "0.05orbit"]) == 2


def test_energy_optimum_spends_less_than_the_torque2_optimum():
    # the torque^2 optimum is feasible for the energy problem, so the energy optimum's
    # integral of |P| cannot exceed it; the objective is that integral (plus the small rho
    # term), recomputed here from the dense design histories
    sc = load(HUB_GIMBAL)
    T = 0.1 * sc.orbit.period
    target = {"hub.roll": math.radians(10.0), "instrument.q1": math.radians(20.0)}
    common = dict(intervals=8, hinge_limits=math.radians(30.0), torque_limits=0.002)
    first = maneuver(sc, target, T, **common)
    best = maneuver(sc, target, T, objective="energy", **common)
    assert best.success
    e_first = first.actuators_table()["energy_abs_J"].sum()
    e_best = best.actuators_table()["energy_abs_J"].sum()
    assert e_best < 0.5 * e_first
    assert best.objective_value == pytest.approx(e_best, rel=2e-2)
    assert np.abs(best.u).max() <= 0.002 * (1 + 1e-9)


def test_a_tree_maneuver_reaches_its_target_and_balances_its_work():
    """A hub carrying two solar-array wings (a tree): slew the hub in roll while one wing's
    drive turns; the replay ends on the target (checked from the replayed quaternion against
    the 3-2-1 angles as given) and the actuators' work equals the change of the Jacobi
    integral."""
    from chainsat.io import model_file

    wing = {"mass_kg": 30.0, "inertia_kg_m2": [10.0, 90.0, 100.0], "parent": "hub"}
    doc = {"name": "wings", "orbit": {"altitude_km": 550.0},
           "body": [{"name": "hub", "mass_kg": 800.0, "inertia_kg_m2": [533.3, 533.3, 533.3]},
                    {"name": "wing_up", "c_m": [3.0, 0.0, 0.0], **wing},
                    {"name": "wing_down", "c_m": [-3.0, 0.0, 0.0], **wing}],
           "hinge": [{"at_m": [1.0, 0.0, 0.0], "stiffness_N_m_per_rad": 0.01},
                     {"at_m": [-1.0, 0.0, 0.0], "stiffness_N_m_per_rad": 0.01}]}
    sc = model_file.from_dict(doc)
    assert not sc.is_chain
    roll, drive = math.radians(10.0), math.radians(5.0)
    res = maneuver_spatial(sc, {"hub.roll": roll, "wing_up.q1": drive},
                           0.1 * sc.orbit.period, intervals=10)
    rep = res.replay()
    assert res.success
    q_end = np.asarray(rep.sim.y)[-1, :4]
    q_goal = rt.euler321_to_quat(0.0, roll, 0.0)
    assert math.degrees(2 * math.acos(min(1.0, abs(float(q_end @ q_goal))))) < 1e-3
    hinges = np.asarray(rep.sim.hinge_coordinates)[-1]
    np.testing.assert_allclose(hinges, [drive, 0.0], atol=math.radians(1e-3))
    jac = rep.sim.jacobi()
    assert abs(rep.work() - (jac[-1] - jac[0])) <= 1e-3 * np.max(np.abs(jac - jac[0]))

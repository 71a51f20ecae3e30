"""Optimal maneuvers: closed forms, the linear limit, replay on the exact model, bad input."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import chainsat
from chainsat.control.gramian import min_energy_slew
from chainsat.control.maneuver import ManeuverError, maneuver
from chainsat.errors import ModelError
from tests.control.helpers import TABLE1, single_body

I33 = 500.0


@pytest.fixture(scope="module")
def table1():
    return chainsat.load(TABLE1)


@pytest.fixture(scope="module")
def big_slew(table1):
    """The issue's example: phi0 = 20 deg, phi1 = -30 deg in a quarter orbit."""
    return maneuver(table1, {"phi0": math.radians(20), "phi1": math.radians(-30)},
                    0.25 * table1.orbit.period, intervals=40)


def test_rigid_body_min_energy_slew_is_cubic():
    """No gravity: min int u^2 rest-to-rest is phi = th (3 s^2 - 2 s^3), u = 6 I th (1-2s)/T^2."""
    T, th = 100.0, 0.3
    r = maneuver(single_body(I33), [th], T, intervals=20)
    s = r.t / T
    assert r.success
    np.testing.assert_allclose(r.u[:, 0], 6 * I33 * th / T**2 * (1 - 2 * s), atol=1e-9 * 0.09)
    np.testing.assert_allclose(r.phi[:, 0], th * (3 * s**2 - 2 * s**3), atol=1e-10)
    assert r.objective_value == pytest.approx(12 * I33**2 * th**2 / T**3, rel=1e-9)
    table = r.actuators_table(per_interval=50)
    # int |u dphi| dt = 9/4 I th^2 / T^2 for the cubic profile
    assert table["energy_abs_J"].iloc[0] == pytest.approx(9 / 4 * I33 * th**2 / T**2, rel=1e-3)


def test_rigid_body_min_mechanical_energy_is_bang_coast_bang():
    """With |u| <= u_max, spent energy >= I w_peak^2 (speed up, then brake), and the least peak
    rate is the bang-coast-bang one: u t_a (T - t_a) / I = th."""
    T, th, umax = 100.0, 0.3, 0.2
    r = maneuver(single_body(I33), [th], T, objective="energy", torque_limits=umax,
                 intervals=40)
    ta = (T - math.sqrt(T**2 - 4 * I33 * th / umax)) / 2
    bound = I33 * (umax * ta / I33) ** 2
    energy = r.actuators_table(per_interval=50)["energy_abs_J"].iloc[0]
    assert bound <= energy * (1 + 1e-9) <= bound * 1.02
    assert np.abs(r.u).max() <= umax * (1 + 1e-9)


def test_electrical_energy_dominated_by_copper_loss_is_the_cubic_slew():
    """With c u^2 >> |u w| the electrical optimum is the minimum int u^2 slew: linear torque."""
    T, th = 100.0, 0.3
    r = maneuver(single_body(I33), [th], T, objective="energy", loss_coefficient=1e6,
                 intervals=20)
    s = r.t / T
    u_cubic = 6 * I33 * th / T**2 * (1 - 2 * s)
    assert r.success
    np.testing.assert_allclose(r.u[:, 0], u_cubic, atol=2e-3 * np.abs(u_cubic).max())


def test_loss_coefficient_must_be_non_negative():
    with pytest.raises(chainsat.ModelError, match="loss_coefficient"):
        maneuver(single_body(I33), [0.1], 100.0, objective="energy", loss_coefficient=-1.0)


def test_small_slew_tends_to_linear_gramian_optimum(table1):
    """As the amplitude shrinks the nonlinear optimum approaches the closed-form linear one."""
    lin = chainsat.linearize(table1)
    T = 0.25 * table1.orbit.period
    gaps = []
    for deg in (2.0, 0.25):
        tgt = np.radians([deg, -1.5 * deg, 0.0, 0.0, 0.0])
        r = maneuver(table1, tgt, T, intervals=30)
        s = min_energy_slew(lin, np.zeros(5), tgt, T)
        gaps.append(abs(r.objective_value / s.cost - 1))
        ul = s.control(r.t)
        assert np.abs(r.u - ul).max() < 3e-3 * np.abs(ul).max()
    assert gaps[1] < 2e-5 < gaps[0]


@pytest.mark.usefixtures("simulator")
def test_replay_on_exact_model_reaches_target(big_slew):
    """The designed torques, flown open loop by chainsat.simulation, reach the target."""
    rp = big_slew.replay()
    assert np.degrees(np.abs(rp.final_angle_error)).max() < 1e-4
    peak_rate = np.abs(big_slew.dphi).max()
    assert np.abs(rp.final_rate_error).max() < 1e-5 * peak_rate
    # replay metrics agree with the design's
    np.testing.assert_allclose(rp.actuators_table()["torque2_N2_m2_s"],
                               big_slew.actuators_table()["torque2_N2_m2_s"], rtol=1e-3)


def test_gravity_changes_the_optimum(table1, big_slew):
    """Gravity torques matter: the same slew in a negligible-gravity orbit costs differently."""
    far = table1.with_orbit(chainsat.Orbit.from_rate(1e-9))
    r = maneuver(far, big_slew.phi_target, big_slew.duration, intervals=40)
    assert abs(r.objective_value / big_slew.objective_value - 1) > 0.05


def test_hinge_limit_is_respected_and_costs(table1, big_slew):
    free_peak = np.abs(big_slew.phi[:, 2]).max()
    assert free_peak > math.radians(1.0)  # B2 swings on the way unless limited
    lim = np.full(4, math.radians(60.0))
    lim[1] = 0.5 * free_peak
    r = maneuver(table1, big_slew.phi_target, big_slew.duration, hinge_limits=lim,
                 intervals=40)
    assert np.abs(r.phi[:, 2]).max() <= lim[1] * (1 + 1e-8)
    assert r.objective_value > big_slew.objective_value


def test_outputs(big_slew):
    ds = big_slew.to_xarray()
    assert set(ds.data_vars) >= {"phi", "phi_abs", "dphi", "torque", "power"}
    assert ds.sizes["actuator"] == 5
    df = big_slew.to_pandas()
    assert "torque[G_E[B0]]" in df.columns
    fig = big_slew.plot()
    assert len(fig.axes) == 4
    assert "Solve_Succeeded" in big_slew.summary()


def test_bad_input(table1):
    T = 0.25 * table1.orbit.period
    with pytest.raises(ModelError, match="hinge limit"):
        maneuver(table1, {"phi1": math.radians(-30)}, T, hinge_limits=math.radians(20))
    with pytest.raises(ModelError, match="duration"):
        maneuver(table1, {"phi0": 0.1}, -5.0)
    with pytest.raises(ModelError, match="objective"):
        maneuver(table1, {"phi0": 0.1}, T, objective="fuel")
    with pytest.raises(ModelError, match="unknown angle"):
        maneuver(table1, {"phi9x": 0.1}, T)


def test_infeasible_duration_reports_status_and_best_iterate():
    with pytest.raises(ManeuverError) as info, \
            pytest.warns(chainsat.ChainsatWarning, match="cannot make this slew"):
        maneuver(single_body(I33), [0.3], 10.0, torque_limits=0.2, intervals=20)
    err = info.value
    assert "Infeasible" in str(err) and "best iterate" in str(err)
    assert err.partial is not None and not err.partial.success
    assert err.partial.max_violation > 1e-6
    assert np.abs(err.partial.u).max() <= 0.2 * (1 + 1e-9)


def test_result_file_describes_the_problem(tmp_path):
    """The NetCDF file alone re-poses the problem: re-solving from its contents gives the same
    torques, and the stored start, target and limits are the ones asked for."""
    import xarray as xr

    from chainsat.control.results import write_dataset
    from chainsat.io.model_file import loads

    sc = chainsat.load(TABLE1.parent / "two_body_sec7.toml")
    T = 0.2 * sc.orbit.period
    r = maneuver(sc, {"phi0": 0.2, "phi1": -0.3}, T, torque_limits=[0.02, 0.004],
                 hinge_limits=0.6, intervals=16)
    path = tmp_path / "m.nc"
    write_dataset(r.to_xarray(), path)
    with xr.open_dataset(path) as ds:
        ds.load()
    np.testing.assert_array_equal(ds["phi_start"], [0.0, 0.0])
    np.testing.assert_array_equal(ds["phi_target"], [0.2, -0.3])
    np.testing.assert_array_equal(ds["torque_limit"], [0.02, 0.004])
    np.testing.assert_array_equal(ds["hinge_limit"], [0.6])
    assert ds.attrs["objective"] == "torque2" and "u^T R u" in ds.attrs["objective_definition"]
    assert ds.attrs["actuators"] == "G_E[B0], G_H[B0-B1]"
    again = maneuver(loads(ds.attrs["spacecraft_toml"]), ds["phi_target"].values,
                     float(ds.attrs["duration_s"]), start=ds["phi_start"].values,
                     actuators=ds.attrs["actuators"].replace(" ", ""),
                     objective=ds.attrs["objective"], torque_limits=ds["torque_limit"].values,
                     hinge_limits=ds["hinge_limit"].values, intervals=int(ds.attrs["intervals"]))
    np.testing.assert_allclose(again.u, r.u, rtol=1e-9, atol=1e-12)
    # the CSV keeps the same description in comment lines
    from chainsat.control.results import csv_text

    text = csv_text(r.to_xarray())
    assert "# phi_target[B1] = -0.2999" in text and "# torque_limit[G_H[B0-B1]] = 0.004" in text


def test_hinge_limit_holds_between_nodes(table1, big_slew):
    """Limits bind at nodes and midpoints; the interpolating cubic and the replay stay within
    the limit up to the interpolation error (a cubic between three bound points)."""
    free_peak = np.abs(big_slew.phi[:, 2]).max()
    lim = np.full(4, math.radians(60.0))
    lim[1] = 0.5 * free_peak
    r = maneuver(table1, big_slew.phi_target, big_slew.duration, hinge_limits=lim,
                 intervals=20)
    _, phi, _, _ = r.sample(2)  # nodes and midpoints
    assert np.abs(phi[:, 2]).max() <= lim[1] * (1 + 1e-8)
    exc = r.hinge_excursion()[1]
    # between two points d = h/2 apart where |phi| <= L, a curve with |phi''| <= K exceeds L by
    # at most K d^2 / 8 = K h^2 / 32; allow four times that (K from the nodes only)
    h = r.duration / 20
    bound = h**2 * np.abs(r.ddphi[:, 2]).max() / 8
    assert exc <= lim[1] + bound
    assert exc < 0.6 * free_peak
    rp_exc = r.replay().hinge_excursion()[1]
    assert rp_exc <= lim[1] + bound


def test_linear_least_peak_torque_is_bang_bang_for_a_free_body():
    """No gravity: the least peak torque of a rest-to-rest slew th in T is 4 I th / T^2 (bang-
    bang), so the shortest time within u_max is 2 sqrt(I th / u_max); torques linear per step
    approach both from above as the steps shrink."""
    from chainsat.control.gramian import min_duration_within_limits, min_peak_ratio

    sc = single_body(I33)
    lin = chainsat.linearize(sc, warn=False)
    th, T, umax = 0.3, 100.0, 0.05
    ratio = min_peak_ratio(lin, np.zeros(1), np.array([th]), T, [0], np.array([umax]), 80)
    exact_ratio = 4 * I33 * th / T**2 / umax
    assert exact_ratio <= ratio <= exact_ratio * 1.03
    t_min = min_duration_within_limits(lin, np.zeros(1), np.array([th]), [0], np.array([umax]),
                                       10.0, 80)
    assert 2 * math.sqrt(I33 * th / umax) <= t_min <= 2 * math.sqrt(I33 * th / umax) * 1.03


def test_an_unlimited_actuator_is_free_in_the_least_peak_torque():
    """An infinite limit leaves that actuator unbounded. The hinge torque alone steers the
    two-body chain (controllable from G_H alone), so with it unlimited the limited main-body
    torque need not act: the least ratio is 0, the limit of a finite hinge limit grown
    without bound."""
    from chainsat.control.gramian import min_peak_ratio

    lin = chainsat.linearize(chainsat.load(TABLE1.parent / "two_body_sec7.toml"), warn=False)
    start, target, T = lin.phi_eq, lin.phi_eq + np.radians([20.0, -30.0]), 1000.0
    free = min_peak_ratio(lin, start, target, T, [0, 2], np.array([0.02, math.inf]), 20)
    wide = min_peak_ratio(lin, start, target, T, [0, 2], np.array([0.02, 1e9]), 20)
    assert abs(free) < 1e-12 and 0.0 <= wide < 1e-6


def test_infeasible_duration_hint_is_checked_on_the_exact_model():
    with pytest.raises(ManeuverError, match=r"solves \(checked\)") as info, \
            pytest.warns(chainsat.ChainsatWarning, match="cannot make this slew"):
        maneuver(single_body(I33), [0.3], 40.0, torque_limits=0.2, intervals=20)
    assert "less than" in str(info.value)


def test_a_slew_out_of_reach_is_announced_before_the_optimization(monkeypatch):
    """The bang-bang bound: a free body needs T >= 2 sqrt(I th / u_max) for a rest-to-rest
    slew th; asked for less, the warning comes before IPOPT runs (the NLP is not even built)."""
    import importlib

    mv = importlib.import_module("chainsat.control.maneuver")  # the module, not the function

    def no_nlp(*args, **kwargs):
        raise AssertionError("the NLP ran")

    monkeypatch.setattr(mv, "_solve", no_nlp)
    th, umax = 0.3, 0.2
    t_min = 2 * math.sqrt(I33 * th / umax)
    with pytest.warns(chainsat.ChainsatWarning, match="cannot make this slew") as rec, \
            pytest.raises(AssertionError, match="the NLP ran"):
        mv.maneuver(single_body(I33), [th], 0.5 * t_min, torque_limits=umax, intervals=20)
    shown = float(str(rec[0].message).split("at least ")[1].split(" s")[0])
    assert t_min <= shown <= 1.05 * t_min
    with warnings.catch_warnings():
        warnings.simplefilter("error", chainsat.ChainsatWarning)  # within reach: silent
        with pytest.raises(AssertionError, match="the NLP ran"):
            mv.maneuver(single_body(I33), [th], 1.5 * t_min, torque_limits=umax, intervals=20)


def test_the_models_hinge_limits_bound_the_maneuver():
    """Hinge.limits (an imported joint range) act as hinge_limits: symmetric ones give the
    maneuver that hinge_limits gives, a one-sided one holds the angle on its side."""
    import dataclasses

    sc = chainsat.load(TABLE1.parent / "two_body_sec7.toml")
    T = 0.2 * sc.orbit.period

    def limited(lo, hi):
        hinge = dataclasses.replace(sc.hinges[0], limits=((lo, hi),))
        return chainsat.Spacecraft(sc.bodies, (hinge,), sc.orbit, name=sc.name)

    target = {"phi0": 0.2, "phi1": -0.3}
    given = maneuver(sc, target, T, hinge_limits=0.32, intervals=16, raise_on_failure=False)
    model = maneuver(limited(-0.32, 0.32), target, T, intervals=16, raise_on_failure=False)
    np.testing.assert_allclose(model.u, given.u, rtol=1e-9, atol=1e-12)
    assert np.abs(model.phi[:, 1]).max() <= 0.32 + 1e-9
    free = maneuver(sc, {"phi0": 0.3, "phi1": 0.0}, T, intervals=16)
    assert free.phi[:, 1].min() < -1e-4  # the hinge swings back on its way unless held
    held = maneuver(limited(0.0, 1.0), {"phi0": 0.3, "phi1": 0.0}, T, intervals=16)
    assert held.phi[:, 1].min() >= -1e-9
    with pytest.raises(ModelError, match=r"target\.B1.*limits_rad"):
        maneuver(limited(0.0, 1.0), target, T, intervals=16)

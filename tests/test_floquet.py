"""Eccentric orbits and Floquet stability, against closed forms and an independent
integration of the single-body pitch equation in true anomaly (Beletsky's equation)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import chainsat
from chainsat.floquet import floquet
from chainsat.model import Body, Hinge, InitialState, Orbit, Spacecraft
from chainsat.simulation.spatial import OutputTimes, Solver, simulate_spatial


def body_on(e: float, inertia, phi0: float = 0.0) -> Spacecraft:
    initial = InitialState((phi0,), (0.0,)) if phi0 else None
    return Spacecraft((Body("B0", 10.0, inertia),), (),
                      Orbit("altitude_km", 500.0, eccentricity=e), initial)


def beletsky(e: float, k: float):
    """(1 + e cos nu) th'' - 2 e sin nu (1 + th') + 3 k sin th cos th = 0, ' = d/dnu."""
    def f(nu, x):
        th, dth = x[0], x[1]
        acc = (2 * e * np.sin(nu) * (1 + dth) - 3 * k * np.sin(th) * np.cos(th)) / (
            1 + e * np.cos(nu))
        out = [dth, acc]
        if len(x) > 2:  # variational equations about the trajectory
            d, dd = x[2:4], x[4:6]
            dacc = (2 * e * np.sin(nu) * dd - 3 * k * np.cos(2 * th) * d) / (1 + e * np.cos(nu))
            out += [dd[0], dd[1], dacc[0], dacc[1]]
        return out
    return f


def test_time_domain_matches_beletsky_in_true_anomaly():
    e, inertia = 0.1, (1.0, 2.0, 2.5)
    k = (inertia[1] - inertia[0]) / inertia[2]
    sc = body_on(e, inertia, phi0=0.1)
    res = simulate_spatial(sc, OutputTimes(2, 100), Solver(rtol=1e-11, atol=1e-13))
    nu = sc.orbit.true_anomaly_at(res.t)
    pitch = np.unwrap(np.radians(res.euler_deg[:, 0, 0]))
    ref = solve_ivp(beletsky(e, k), (0, nu[-1]), [0.1, 0.0], t_eval=nu, rtol=1e-12,
                    atol=1e-13, method="DOP853")
    np.testing.assert_allclose(pitch, ref.y[0], atol=1e-8)


def test_small_eccentricity_limit_is_circular():
    inertia = (1.0, 2.0, 2.5)
    circ = simulate_spatial(body_on(0.0, inertia, 0.1), OutputTimes(1, 50))
    ecc = simulate_spatial(body_on(1e-12, inertia, 0.1), OutputTimes(1, 50))
    np.testing.assert_allclose(ecc.euler_deg, circ.euler_deg, atol=1e-8)


def test_circular_multipliers_are_the_modal_exponentials():
    sc = body_on(0.0, (1.0, 3.0, 3.5))
    res = floquet(sc)
    f = chainsat.linearize(sc, spatial=True).modes().damped_cycles_per_orbit
    expected = np.concatenate([np.exp(2j * np.pi * f), np.exp(-2j * np.pi * f)])
    for mu in expected:
        assert np.min(np.abs(res.multipliers - mu)) < 1e-6
    assert res.stable


def test_small_e_periodic_response_is_the_linear_closed_form():
    # linearized Beletsky: th'' + 3 k th = 2 e sin nu  ->  th = 2 e sin nu / (3 k - 1)
    e, inertia = 1e-3, (1.0, 3.0, 3.5)
    k = (inertia[1] - inertia[0]) / inertia[2]
    res = floquet(body_on(e, inertia))
    assert res.peak_deg[0, 0] == pytest.approx(np.degrees(2 * e / (3 * k - 1)), rel=2e-3)
    assert res.peak_deg[0, 1] == 0.0 and res.peak_deg[0, 2] == 0.0


def test_parametric_resonance_at_half_a_cycle_per_orbit():
    # sqrt(3 k) = 1/2 cycle per orbit: the principal parametric resonance of pitch
    e, inertia = 0.02, (1.0, 7.0 / 6.0, 2.0)
    k = (inertia[1] - inertia[0]) / inertia[2]
    res = floquet(body_on(e, inertia))
    assert "-1" in res.kinds() and "parametric resonance" in res.verdict()
    pitch_mu = sorted(m.real for m, kind in zip(res.multipliers, res.kinds(), strict=True)
                      if abs(m.imag) < 1e-9 and m.real < 0)
    # independent: periodic solution of Beletsky's equation by shooting in nu, then its
    # monodromy from the variational equations
    f = beletsky(e, k)
    x = np.zeros(2)
    for _ in range(20):
        z = np.concatenate([x, [1.0, 0.0, 0.0, 1.0]])
        sol = solve_ivp(f, (0, 2 * np.pi), z, rtol=1e-12, atol=1e-14, method="DOP853")
        end = sol.y[:, -1]
        Phi = np.array([[end[2], end[3]], [end[4], end[5]]])
        F = end[:2] - x
        if np.max(np.abs(F)) < 1e-12:
            break
        x = x - np.linalg.solve(Phi - np.eye(2), F)
    mu_ref = np.sort(np.linalg.eigvals(Phi).real)
    np.testing.assert_allclose(pitch_mu, mu_ref, atol=2e-5)


def test_modes_refuse_an_eccentric_orbit_and_stability_cli(tmp_path):
    model = tmp_path / "ecc.toml"
    model.write_text("[orbit]\naltitude_km = 500\neccentricity = 0.05\n[[body]]\nmass_kg = 10\n"
                     "inertia_kg_m2 = [1.0, 3.0, 3.5]\n")
    with pytest.raises(chainsat.ModelError, match="Floquet"):
        chainsat.linearize(chainsat.load(model))
    run = subprocess.run([sys.executable, "-m", "chainsat", "stability", str(model), "--json"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    doc = json.loads(run.stdout)
    assert doc["stable"] and doc["eccentricity"] == 0.05
    bad = subprocess.run([sys.executable, "-m", "chainsat", "modes", str(model)],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr


def test_perigee_inside_the_planet_is_an_error():
    with pytest.raises(chainsat.ModelError, match="perigee"):
        Orbit("radius_km", 7000.0, eccentricity=0.2)


def test_sweep_floquet_chart_finds_the_resonance_tongue(tmp_path):
    from chainsat.sweep import sweep

    sc = body_on(0.0, (60.0, 70.0, 120.0))  # 3 (I22 - I11) / I33 = 1/4: half a cycle per orbit
    ds = sweep(sc, grid={"orbit.eccentricity": [0.0, 0.02],
                         "B0.inertia_kg_m2[1]": [70.0, 90.0]}, analysis="floquet", workers=1,
               progress=False)
    kind = ds["floquet_kind"].values
    assert kind[0, 0] == "stable" and kind[0, 1] == "stable"  # circular: modes, no forcing
    assert kind[1, 0] == "parametric resonance"               # e > 0 on the resonance
    assert kind[1, 1] == "stable"                             # e > 0 away from it
    assert ds["floquet_max_multiplier"].values[1, 0] > 1.0


def ball_chain(e: float) -> Spacecraft:
    # modes at 0.67, 1.16, 1.81, 1.98, 2.35, 3.13 cycles per orbit: clear of the resonances
    bodies = (Body("B0", 100.0, (40.0, 50.0, 70.0), l=(1.0, 0.0, 0.0)),
              Body("B1", 20.0, (5.0, 8.0, 9.0), c=(0.8, 0.0, 0.0)))
    return Spacecraft(bodies, (Hinge(kind="spherical", stiffness=(2e-5, 3e-5, 1e-5)),),
                      Orbit("altitude_km", 600.0, eccentricity=e))


def test_batched_monodromy_equals_one_flow_per_difference():
    # the batch of perturbed copies (shared steps) against separate integrations
    sc = ball_chain(0.05)
    fast = floquet(sc)
    slow = floquet(sc, Solver(rtol=1e-12, atol=1e-14), monodromy="differences")
    assert fast.multipliers.shape == slow.multipliers.shape == (12,)
    for mu in slow.multipliers:
        assert np.min(np.abs(fast.multipliers - mu)) < 1e-6
    np.testing.assert_allclose(fast.y0, slow.y0, atol=1e-9)
    np.testing.assert_allclose(fast.peak_deg, slow.peak_deg, atol=1e-6)
    assert fast.stable and fast.peak_deg[0, 0] > 1.0  # a driven, stable periodic solution


def test_batched_circular_multipliers_of_a_chain_are_the_modal_exponentials():
    sc = ball_chain(0.0)
    res = floquet(sc)
    f = chainsat.linearize(sc, spatial=True).modes().damped_cycles_per_orbit
    expected = np.concatenate([np.exp(2j * np.pi * f), np.exp(-2j * np.pi * f)])
    assert len(expected) == len(res.multipliers) == 12
    for mu in expected:
        assert np.min(np.abs(res.multipliers - mu)) < 1e-6


def test_unknown_monodromy_route_is_a_model_error():
    with pytest.raises(chainsat.ModelError, match="monodromy"):
        floquet(body_on(0.0, (1.0, 3.0, 3.5)), monodromy="complex-step")


def test_table1_floquet_chart_on_two_dask_workers(table1):
    import dataclasses

    import xarray as xr

    from chainsat.sweep import sweep

    distributed = pytest.importorskip("distributed")
    grid = {"orbit.eccentricity": [0.0, 0.05], "B4.mass_kg": [30.0, 60.0]}
    serial = sweep(table1, grid=grid, analysis="floquet", workers=1)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        on_dask = sweep(table1, grid=grid, analysis="floquet",
                        scheduler=cluster.scheduler_address, chunk=1)
    xr.testing.assert_identical(on_dask, serial)
    # circular: the multipliers lie on the unit circle exactly when every mode is undamped
    # and real (Table 1's modes are)
    assert np.all(chainsat.linearize(table1, spatial=True).modes().damped_cycles_per_orbit > 0)
    assert np.all(serial["floquet_stable"].values[0])
    # e > 0: one point against one flow per difference
    body = dataclasses.replace(table1.bodies[4], mass=60.0)
    sc = dataclasses.replace(table1, bodies=(*table1.bodies[:4], body),
                             orbit=dataclasses.replace(table1.orbit, eccentricity=0.05))
    ref = floquet(sc, Solver(rtol=1e-9, atol=1e-12), monodromy="differences")
    assert serial["floquet_max_multiplier"].values[1, 1] == pytest.approx(
        np.max(np.abs(ref.multipliers)), abs=1e-6)


@settings(max_examples=15)
@given(e=st.floats(0.0, 0.2), i1=st.floats(0.3, 1.0), i2=st.floats(0.3, 1.0))
@example(e=0.000139589, i1=0.3125, i2=1.0)  # the worst case found so far: 2.3e-6
def test_undamped_multipliers_conserve_phase_volume(e, i1, i2):
    # Liouville: the one-orbit map of an undamped body conserves phase volume, so the
    # multipliers multiply to 1, whatever the coordinates (the same at both ends of a period)
    # and whether or not the periodic solution is stable
    i3 = 1.0
    assume(i3 <= i1 + i2 and abs(i1 - i2) <= i3)  # a rigid body's moments
    try:
        res = floquet(body_on(e, (i1, i2, i3)))
    except chainsat.SimulationError:
        assume(False)
    # a multiplier of size M leaves its reciprocal with errors of ~M times those of the
    # monodromy's entries: judge the well-conditioned cases
    assume(np.max(np.abs(res.multipliers)) < 10.0)
    # near I2 = I3 at small e the monodromy's determinant is off by up to ~2.3e-6 (found by
    # hypothesis; the same before the current code): 1e-5 bounds it, with that case pinned
    assert abs(np.prod(res.multipliers) - 1.0) < 1e-5


def hinged_pair(e: float) -> Spacecraft:
    """Two bodies and a revolute hinge about t3, all in the orbit plane: a planar chain."""
    bodies = (Body("B0", 100.0, (40.0, 50.0, 70.0), l=(1.0, 0.0, 0.0)),
              Body("B1", 20.0, (5.0, 8.0, 9.0), c=(0.8, 0.0, 0.0)))
    return Spacecraft(bodies, (Hinge(stiffness=2e-5),), Orbit("altitude_km", 600.0,
                                                              eccentricity=e))


def full_route(sc: Spacecraft, planar: bool):
    """The batched route iterating on every minimal coordinate (``planar=False``) or on the
    in-plane ones only."""
    from chainsat import floquet as fq
    from chainsat.dynamics import spatial_linear as sl
    from chainsat.dynamics.spatial_model import SpatialModel

    model = SpatialModel.from_spacecraft(sc)
    nv = model.layout.nv
    y_ref, _ = sl.equilibrium(model, max_iter=0)
    scale = np.concatenate([np.ones(nv), np.full(nv, model.omega)])
    return fq._floquet_batched(sc, model, y_ref, scale, Solver(rtol=1e-11, atol=1e-13),
                               1e-9, 12, 1e-6, planar=planar)


@pytest.mark.parametrize("sc", [body_on(0.1, (1.0, 3.0, 3.5)), hinged_pair(0.05)],
                         ids=["body", "pair"])
def test_planar_route_equals_the_full_batched_route(sc):
    from chainsat.dynamics import spatial_linear as sl
    from chainsat.dynamics.spatial_model import SpatialModel
    from chainsat.floquet import in_plane_coordinates

    model = SpatialModel.from_spacecraft(sc)
    sub = in_plane_coordinates(sc, model, sl.equilibrium(model, max_iter=0)[0])
    assert sub is not None and len(sub) == 2 * sc.n_bodies  # pitch and hinge angles, rates
    planar, full = full_route(sc, True), full_route(sc, False)
    assert planar.multipliers.shape == full.multipliers.shape == (2 * model.layout.nv,)
    for mu in full.multipliers:
        assert np.min(np.abs(planar.multipliers - mu)) < 1e-8
    np.testing.assert_allclose(planar.y0, full.y0, atol=1e-9)
    # the periodic solution stays in the orbit plane: no roll or yaw
    assert np.all(planar.peak_deg[:, 1:] == 0.0) and planar.peak_deg[0, 0] > 0.1


def test_planar_chain_circular_multipliers_are_the_modal_exponentials():
    sc = hinged_pair(0.0)
    res = floquet(sc)
    f = chainsat.linearize(sc, spatial=True).modes().damped_cycles_per_orbit
    expected = np.concatenate([np.exp(2j * np.pi * f), np.exp(-2j * np.pi * f)])
    assert len(expected) == len(res.multipliers) == 8
    for mu in expected:
        assert np.min(np.abs(res.multipliers - mu)) < 1e-6


def test_out_of_plane_geometry_takes_the_full_route():
    from chainsat.dynamics import spatial_linear as sl
    from chainsat.dynamics.spatial_model import SpatialModel
    from chainsat.floquet import in_plane_coordinates

    for sc in (ball_chain(0.05), body_on(0.05, ((1.0, 0.0, 0.1), (0.0, 3.0, 0.0),
                                                  (0.1, 0.0, 3.5)))):
        model = SpatialModel.from_spacecraft(sc)
        assert in_plane_coordinates(sc, model, sl.equilibrium(model, max_iter=0)[0]) is None


def test_without_peaks_the_multipliers_are_the_same():
    sc = body_on(0.1, (1.0, 3.0, 3.5))
    with_peaks, without = floquet(sc), floquet(sc, peaks=False)
    np.testing.assert_array_equal(without.multipliers, with_peaks.multipliers)
    assert np.all(np.isnan(without.peak_deg)) and without.peak_deg.shape == (1, 3)


@pytest.mark.parametrize("monodromy", ["batched", "differences"])
def test_shooting_shows_its_iterations_only_when_asked(monodromy, capfd):
    sc = body_on(0.05, (1.0, 3.0, 3.5))
    quiet = floquet(sc, monodromy=monodromy)
    assert capfd.readouterr().err == ""  # the default (sweeps, the Python API): silent
    shown = floquet(sc, monodromy=monodromy, progress=True)
    err = capfd.readouterr().err
    assert "Newton shooting" in err and "residual" in err
    np.testing.assert_allclose(shown.multipliers, quiet.multipliers)


def _beletsky_periodic(e: float, k: float, x: np.ndarray):
    """Periodic pitch solution of Beletsky's equation by Newton shooting in true anomaly from
    ``x`` = (theta, dtheta/dnu) at perigee; its monodromy from the variational equations."""
    f = beletsky(e, k)
    for _ in range(30):
        sol = solve_ivp(f, (0, 2 * np.pi), np.concatenate([x, [1.0, 0.0, 0.0, 1.0]]),
                        rtol=1e-12, atol=1e-14, method="DOP853")
        end = sol.y[:, -1]
        Phi = np.array([[end[2], end[3]], [end[4], end[5]]])
        F = end[:2] - x
        if np.max(np.abs(F)) < 1e-11:
            return x, np.linalg.eigvals(Phi)
        x = x - np.linalg.solve(Phi - np.eye(2), F)
    raise AssertionError("the reference shooting did not converge")


@pytest.mark.slow
def test_the_chart_finds_periodic_solutions_far_from_the_vertical():
    """Two points of the eccentric_resonance chart where shooting from the vertical fails but a
    stable periodic pitch libration of 23-27 deg exists (found independently on Beletsky's
    planar pitch equation in true anomaly): the chart continues to them."""
    import warnings

    from chainsat.io import model_file
    from chainsat.sweep import Options, _floquet_continued, run_chunk

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        base = chainsat.load(chainsat.examples.path("eccentric_resonance"))
    I11, I33 = base.bodies[0].inertia[0][0], base.bodies[0].inertia[2][2]
    names = ["orbit.eccentricity", "B0.inertia_kg_m2[1]"]
    # I22 = 64.84848, e = 0.2090909: from the vertical with dtheta/dnu = -0.4030427
    e, i22 = 0.2090909, 64.84848
    _, mu_ref = _beletsky_periodic(e, (i22 - I11) / I33, np.array([0.0, -0.4030427]))
    assert np.allclose(np.abs(mu_ref), 1.0, atol=1e-6)  # stable, on the unit circle
    doc = model_file.to_dict(base)
    from chainsat.sweep_paths import _set

    for name, v in zip(names, (e, i22), strict=True):
        _set(doc, name, v)
    sc = model_file.from_dict(doc)
    with pytest.raises(chainsat.SimulationError):
        floquet(sc, peaks=False)  # shooting from the vertical does not reach it
    res = _floquet_continued(sc, Solver(rtol=1e-9, atol=1e-12), np.array([[e, i22]]), 0, {},
                             np.ones(2))
    assert res is not None and res.stable
    for mu in mu_ref:  # Beletsky's pitch multipliers are among the 3-D body's
        assert np.min(np.abs(res.multipliers - mu)) < 1e-5
    # e = 0.1697, I22 = 67.27, through the chart's own chunk: found, |mu| = 1
    out = run_chunk(model_file.to_dict(base), names, np.array([[0.1697, 67.27]]),
                    Options(("floquet",), rtol=1e-9, atol=1e-12))
    assert out["status"][0] == "ok" and out["floquet_kind"][0] == "stable"
    assert abs(out["floquet_max_multiplier"][0] - 1.0) < 1e-6

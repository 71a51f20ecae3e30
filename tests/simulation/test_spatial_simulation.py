"""Three-dimensional simulation: the planar limit, conservation, files and the CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import chainsat
from chainsat.simulation.spatial import OutputTimes, Solver, initial_state_spatial, simulate_spatial

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_planar_chain_is_the_exact_special_case(table1):
    planar = chainsat.simulate(table1, OutputTimes(2, 50))
    res = simulate_spatial(table1, OutputTimes(2, 50))
    np.testing.assert_allclose(res.euler_deg[:, :, 0], planar.phi_abs_deg, atol=1e-7)
    # out-of-plane motion stays exactly zero for planar geometry and state
    assert np.all(res.euler_deg[:, :, 1:] == 0.0)


def test_spherical_hinges_with_a_planar_state_stay_planar(table1):
    import dataclasses

    sc = dataclasses.replace(table1, hinges=tuple(chainsat.Hinge(kind="spherical")
                                                  for _ in table1.hinges))
    assert sc.needs_3d is False or not sc.is_planar
    res = chainsat.simulate(sc, OutputTimes(1, 40))
    planar = chainsat.simulate(table1, OutputTimes(1, 40))
    np.testing.assert_allclose(res.euler_deg[:, :, 0], planar.phi_abs_deg, atol=1e-7)
    assert np.all(res.euler_deg[:, :, 1:] == 0.0)


def test_example_conserves_its_jacobi_integral_and_quaternion_norms():
    sc = chainsat.load(EXAMPLES / "boom_gimbal.toml")
    res = chainsat.simulate(sc, OutputTimes(1, 100))
    assert res.complete
    assert res.jacobi_drift() < 1e-8
    lay = res.layout
    for k in range(lay.n):
        if lay.kinds[k] in ("base", "spherical"):
            s = lay.q_start[k]
            norms = np.linalg.norm(res.y[:, s:s + 4], axis=1)
            assert np.max(np.abs(norms - 1.0)) < 1e-9


def test_energy_balance_with_dampers_and_hinge_torque():
    # Work of a constant hinge torque and the dampers' dissipation close the Jacobi balance
    sc = chainsat.load(EXAMPLES / "boom_gimbal.toml")
    import dataclasses

    hinges = (sc.hinges[0], dataclasses.replace(sc.hinges[1], damping=0.01))
    sc = dataclasses.replace(sc, hinges=hinges)
    tau = np.array([0.0, 0.0, 0.0, 1e-4, -1e-4])
    res = simulate_spatial(sc, OutputTimes(0.25, 8000), Solver(rtol=1e-11, atol=1e-13),
                           hinge_torque=tau)
    lay = res.layout
    v = res.y[:, lay.nq + 3:]
    d = np.array([0.0, 0.0, 0.0, 0.01, 0.01])
    power = v @ tau - np.sum(d * v**2, axis=1)
    from scipy.integrate import cumulative_simpson

    work = cumulative_simpson(power, x=res.t, initial=0.0)
    h = res.jacobi() - res.jacobi()[0]
    assert np.max(np.abs(h - work)) < 1e-4 * np.max(np.abs(work))


def test_paper_model_refuses_a_three_dimensional_spacecraft():
    sc = chainsat.load(EXAMPLES / "boom_gimbal.toml")
    with pytest.raises(chainsat.ModelError, match="three-dimensional"):
        chainsat.simulate(sc, 0.1, model="paper")


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "chainsat", *args], capture_output=True,
                          text=True, timeout=300)


def test_cli_modes_and_simulate_of_the_example(tmp_path):
    model = str(EXAMPLES / "boom_gimbal.toml")
    out = _cli("modes", model, "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)["modes_3d"]
    res = chainsat.linearize(chainsat.load(model)).modes()
    np.testing.assert_allclose(doc["damped_cycles_per_orbit"], res.damped_cycles_per_orbit)
    np.testing.assert_allclose(doc["cycles_per_orbit"], res.cycles_per_orbit)
    assert len(doc["mass_matrix"]) == 8 and doc["stable"]
    nc = tmp_path / "run.nc"
    run = _cli("simulate", model, "--orbits", "0.2", "--out", str(nc))
    assert run.returncode == 0, run.stderr
    import xarray as xr

    with xr.open_dataset(nc) as ds:
        assert ds["quaternion"].dims == ("time", "body", "component")
        assert list(ds["component"].values) == ["w", "x", "y", "z"]
        q = ds["quaternion"].values
        np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-9)
        assert ds["hinge_load_force"].attrs["units"] == "N"
        # hinge coordinates carry the names the modal analysis gives them
        assert list(ds["hinge_dof"].values) == list(res.dof_names[3:])
        assert list(ds["hinge_dof"].values)[:1] == ["rot[hub-boom].x"]
    bad = _cli("simulate", model, "--orbits", "0.1", "--model", "paper")
    assert bad.returncode == 2 and "Traceback" not in bad.stderr


def test_inverse_square_planar_limit_and_conservation(table1):
    planar = chainsat.simulate(table1, OutputTimes(1, 40), model="inverse-square")
    res = simulate_spatial(table1, OutputTimes(1, 40), field="inverse-square")
    np.testing.assert_allclose(res.euler_deg[:, :, 0], planar.phi_abs_deg, atol=1e-7)
    boom = chainsat.load(EXAMPLES / "boom_gimbal.toml")
    run = chainsat.simulate(boom, OutputTimes(0.5, 100), model="inverse-square")
    assert run.settings["field"] == "inverse-square"
    assert run.jacobi_drift() < 1e-9


def test_inverse_square_force_is_the_gradient_of_its_potential():
    import dataclasses

    from chainsat.dynamics import articulated as ab
    from chainsat.dynamics import spatial_linear as sl
    from chainsat.dynamics import spatial_model as sm

    sc = chainsat.load(EXAMPLES / "boom_gimbal.toml")
    sc = dataclasses.replace(sc, hinges=tuple(dataclasses.replace(h, stiffness=0.0)
                                              for h in sc.hinges))
    model = sm.SpatialModel.from_spacecraft(sc)
    lay = model.layout
    y = initial_state_spatial(sc, model)
    mu, radius = sc.orbit.planet.mu, sc.orbit.radius
    data = model.create_data()
    ab.rhs_field(model.ints, model.props, model.omega, 0.0, model.omega**2, mu, radius, y,
                 np.zeros((model.n, 3)), np.zeros(lay.nv - 3), data.ws, data.IA, data.tmp,
                 data.out)
    Q = sl.linear_matrices(model, y)["M"] @ data.out[lay.nq:]
    grad = np.zeros(lay.nv)
    for j in range(lay.nv):
        dx = np.zeros(lay.nv)
        dx[j] = 1e-6
        grad[j] = (sm.jacobi_integral(model, sl.from_minimal(model, y, dx), mu, radius)
                   - sm.jacobi_integral(model, sl.from_minimal(model, y, -dx), mu, radius)) / 2e-6
    np.testing.assert_allclose(Q, -grad, atol=1e-8 * np.abs(Q).max())


def test_inverse_square_approaches_the_gravity_gradient_as_1_over_radius(table1):
    import dataclasses

    sc = dataclasses.replace(table1, hinges=tuple(chainsat.Hinge(kind="spherical")
                                                  for _ in table1.hinges))
    gaps = []
    for alt in (7e3, 7e4):
        orbit = chainsat.Orbit("radius_km", alt)
        run = [simulate_spatial(sc.with_orbit(orbit), OutputTimes(0.5, 20), field=f)
               for f in ("gravity-gradient", "inverse-square")]
        gaps.append(np.abs(run[0].euler_deg - run[1].euler_deg).max())
    assert gaps[0] / gaps[1] == pytest.approx(10.0, rel=1e-3)


def test_compiled_loop_equals_scipy_stepping():
    sc = chainsat.load(EXAMPLES / "boom_gimbal.toml")
    fast = simulate_spatial(sc, OutputTimes(0.5, 40), Solver(backend="compiled"))
    slow = simulate_spatial(sc, OutputTimes(0.5, 40), Solver(backend="scipy"))
    assert fast.settings["backend"] == "compiled" and fast.complete
    np.testing.assert_allclose(fast.y, slow.y, atol=1e-9)
    # output times that do not start at 0: the state is still the one given at t = 0
    t_end = (sc.orbit.period * 0.25,)
    one = [simulate_spatial(sc, OutputTimes(t=t_end), Solver(backend=b)) for b in
           ("compiled", "scipy")]
    np.testing.assert_allclose(one[0].y, one[1].y, atol=1e-9)
    assert np.max(np.abs(one[0].y[-1] - initial_state_spatial(sc, one[0].spatial_model))) > 1e-3
    with pytest.raises(chainsat.ModelError, match="DOP853"):
        Solver(method="RK45", backend="compiled")


def test_cli_three_dimensional_torques(tmp_path):
    from chainsat.cli import main

    model = str(EXAMPLES / "boom_gimbal.toml")
    nc = tmp_path / "t.nc"
    code = main(["simulate", model, "--orbits", "0.05", "--body-torque", "0,0,1e-3,0,0,0,0,0,0",
                 "--hinge-torque", "0,0,0,1e-4,0", "--out", str(nc)])
    assert code == 0
    sc = chainsat.load(model)
    ref = simulate_spatial(sc, OutputTimes(0.05, 200),
                           body_torque=np.array([[0, 0, 1e-3], [0, 0, 0], [0, 0, 0]]),
                           hinge_torque=np.array([0, 0, 0, 1e-4, 0]))
    import xarray as xr

    with xr.open_dataset(nc) as ds:
        np.testing.assert_allclose(ds["quaternion"].values, ref.quaternion, atol=1e-9)
    assert main(["simulate", model, "--orbits", "0.05", "--hinge-torque", "0,1"]) == 2


def test_cli_json_and_hinge_loads_of_a_chain_at_rest_on_the_vertical(capsys):
    """At rest on the local vertical the gimbal holds the instrument against the tidal force,
    3 Omega^2 m d (d: its mass centre's distance from the composite one), with no torque."""
    import json

    from chainsat.cli import main

    model = EXAMPLES / "hub_gimbal.toml"
    assert main(["simulate", str(model), "--orbits", "0.05", "--json", "--hinge-loads"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["three_dimensional"] and doc["complete"]
    sc = chainsat.load(model)
    hub, instrument = sc.bodies
    x_instrument = hub.l[0] + instrument.c[0]  # both on t1, from the hub's mass centre
    d = x_instrument * (1.0 - instrument.mass / sc.total_mass)
    expected = 3.0 * sc.orbit.rate**2 * instrument.mass * d
    peak = doc["hinge_loads"]["hub-instrument"]
    assert peak["max_abs_force_N"] == pytest.approx(expected, rel=1e-9)
    assert peak["max_abs_torque_N_m"] <= 1e-12 * expected * d
    for body in doc["bodies"].values():
        assert body["max_abs_pitch_deg"] == body["max_abs_roll_deg"] == 0.0
    assert doc["jacobi_drift"]["relative"] is None  # at rest: no excitation energy to divide by
    assert main(["simulate", str(model), "--orbits", "0.05", "--hinge-loads"]) == 0
    text = capsys.readouterr().out
    assert "hub-instrument" in text and f"{expected:.4e}" in text


def test_cli_json_has_the_same_keys_and_values_for_a_planar_run_and_its_3d_run(capsys):
    """The keys every run has mean the same: Table 1 planar and with --3d agree on them."""
    import json

    from chainsat.cli import main

    docs = []
    for extra in ([], ["--3d"]):
        assert main(["simulate", str(EXAMPLES / "table1.toml"), "--orbits", "0.2", "--json",
                     "--hinge-loads", *extra]) == 0
        docs.append(json.loads(capsys.readouterr().out))
    planar, spatial = docs
    assert (planar["three_dimensional"], spatial["three_dimensional"]) == (False, True)
    for body, peaks in spatial["bodies"].items():
        for key, value in peaks.items():
            assert planar["bodies"][body][key] == pytest.approx(value, abs=1e-7), key
    for hinge, loads in spatial["hinge_loads"].items():
        assert planar["hinge_loads"][hinge]["max_abs_force_N"] == pytest.approx(
            loads["max_abs_force_N"], rel=1e-7)
    assert planar["jacobi_drift"]["excitation_energy_J"] == pytest.approx(
        spatial["jacobi_drift"]["excitation_energy_J"], rel=1e-7)

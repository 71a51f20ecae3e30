"""Sweeps: results equal independent per-sample analyses, serial = local processes = Dask."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from hypothesis import event, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import chainsat
from chainsat.cli import main
from chainsat.dynamics import exact
from chainsat.errors import ChainsatWarning, ModelError
from chainsat.sweep import _probe, sweep, write_netcdf
from tests.strategies import chains

TABLE1 = Path(__file__).resolve().parents[1] / "examples" / "table1.toml"


@pytest.fixture(scope="module")
def sc():
    return chainsat.load(TABLE1)


def _with_body(sc, index, **changes):
    bodies = list(sc.bodies)
    bodies[index] = dataclasses.replace(bodies[index], **changes)
    return chainsat.Spacecraft(tuple(bodies), sc.hinges, sc.orbit, sc.initial, sc.name)


def _scipy_peaks(sc, orbits, nt):
    """Peak |phi_0p| in degrees from scipy's DOP853 on the O(N^2) exact model."""
    arrays = sc.arrays
    n = arrays.n
    model = exact.PlanarModel.from_arrays(arrays)
    phi, rate = sc.initial.relative()
    y0 = np.r_[np.cumsum(phi), np.cumsum(rate) * arrays.omega]

    def f(_t, y):
        return np.r_[y[n:], exact.accelerations(model, y[:n], y[n:], np.zeros(n))]

    t_eval = np.linspace(0.0, orbits * sc.orbit.period, nt)
    sol = solve_ivp(f, (0.0, t_eval[-1]), y0, method="DOP853", rtol=1e-10, atol=1e-13,
                    t_eval=t_eval)
    return np.degrees(np.abs(sol.y[:n]).max(axis=1))


@pytest.fixture(scope="module")
def grid_serial(sc):
    return sweep(sc, grid={"B1.inertia_kg_m2[0]": [100.0, 1400.0, 2400.0],
                           "B4.mass_kg": [-1.0, 30.0, 60.0, 90.0]}, workers=1)


def test_grid_matches_linearize_and_records_failures(sc, grid_serial) -> None:
    ds = grid_serial
    assert ds["eigenvalue"].dims == ("B1.inertia_kg_m2[0]", "B4.mass_kg", "mode")
    # the negative mass column failed with the model-file reason, and did not stop the sweep
    bad = ds["status"].sel({"B4.mass_kg": -1.0}).values
    assert all("body[4].mass_kg" in s and "> 0 kg" in s for s in bad)
    assert np.all(np.isnan(ds["eigenvalue"].sel({"B4.mass_kg": -1.0})))
    assert int(ds["ok"].sum()) == 9
    stable_seen = set()
    for i11 in (100.0, 1400.0, 2400.0):
        for m4 in (30.0, 90.0):
            b1 = sc.bodies[1]
            inertia = np.array(b1.inertia)
            inertia[0, 0] = i11
            other = _with_body(_with_body(sc, 1, inertia=inertia), 4, mass=m4)
            ref = chainsat.linearize(other, warn=False).modes()
            got = ds.sel({"B1.inertia_kg_m2[0]": i11, "B4.mass_kg": m4})
            np.testing.assert_allclose(got["eigenvalue"].values, ref.eigenvalues, rtol=1e-9)
            assert bool(got["stable"]) == ref.stable
            stable_seen.add(ref.stable)
    assert stable_seen == {True, False}  # the grid crosses the stability boundary


def test_local_processes_equal_serial(sc, grid_serial) -> None:
    ds = sweep(sc, grid={"B1.inertia_kg_m2[0]": [100.0, 1400.0, 2400.0],
                         "B4.mass_kg": [-1.0, 30.0, 60.0, 90.0]}, workers=2, chunk=3)
    xr.testing.assert_identical(ds, grid_serial)


def test_monte_carlo_response_on_dask_equals_serial(sc, tmp_path) -> None:
    distributed = pytest.importorskip("distributed")
    kwargs = {"vary": {"B1.mass_kg": ("normal", 30.0, 20.0),
                       "initial.phi_deg[0]": ("uniform", 0.0, 5.0)},
              "samples": 24, "seed": 3, "analysis": ("modes", "response"), "orbits": 1.0,
              "samples_per_orbit": 40}
    serial = sweep(sc, workers=1, **kwargs)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        on_dask = sweep(sc, scheduler=cluster.scheduler_address, chunk=5, **kwargs)
    xr.testing.assert_identical(on_dask, serial)
    # draws below zero mass are recorded failures; the rest have responses
    masses = serial["B1.mass_kg"].values
    assert np.any(masses <= 0) and np.all(serial["ok"].values == (masses > 0))
    ok = serial.where(serial["ok"], drop=True)
    assert np.all(ok["peak_abs_deg"].values > 0)
    # one sample integrated independently (compiled path vs scipy on the O(N^2) model)
    i = int(np.flatnonzero(serial["ok"].values)[0])
    one = _with_body(sc, 1, mass=float(masses[i]))
    phi = np.array(one.initial.phi)
    phi[0] = np.radians(float(serial["initial.phi_deg[0]"].values[i]))
    one = one.with_initial(dataclasses.replace(one.initial, phi=tuple(phi)))
    np.testing.assert_allclose(serial["peak_abs_deg"].values[i], _scipy_peaks(one, 1.0, 41),
                               rtol=1e-6)
    path = tmp_path / "mc.nc"
    write_netcdf(serial, path)
    back = xr.load_dataset(path)
    np.testing.assert_array_equal(back["peak_abs_deg"].values, serial["peak_abs_deg"].values)
    assert list(back["status"].values) == list(serial["status"].values)


def test_cli_sweep_writes_netcdf_and_map(tmp_path, capsys) -> None:
    out, png = tmp_path / "map.nc", tmp_path / "map.png"
    code = main(["sweep", str(TABLE1), "--grid", "B1.inertia_kg_m2[0]=100:2400:4",
                 "--grid", "B4.inertia_kg_m2[0]=100:4000:3", "--out", str(out),
                 "--plot", str(png), "--workers", "1", "--no-progress"])
    assert code == 0
    ds = xr.load_dataset(out)
    assert ds["stable"].shape == (4, 3)
    assert png.stat().st_size > 1000
    assert "12 samples, 0 failed" in capsys.readouterr().out


@pytest.mark.parametrize("args", [
    ["--grid", "B9.mass_kg=1:2:3"],
    ["--grid", "B1.mass_kg=1:2"],
    ["--vary", "B1.mass_kg=gauss(1,2)", "--samples", "3"],
])
def test_cli_bad_parameter_exits_2_without_file(tmp_path, capsys, args) -> None:
    out = tmp_path / "x.nc"
    assert main(["sweep", str(TABLE1), *args, "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("chainsat: error:") and "Traceback" not in err
    assert not out.exists()


def _single_body_3d(I11: float, I22: float, I33: float) -> chainsat.Spacecraft:
    """One rigid body whose initial attitude is rolled: only the three-dimensional model
    represents it (the linearization about the vertical does not depend on the start)."""
    from chainsat.model import SpatialInitialState

    roll = SpatialInitialState(((np.cos(0.005), 0.0, np.sin(0.005), 0.0),), ((0.0, 0.0, 0.0),))
    return chainsat.Spacecraft((chainsat.Body("B0", 50.0, (I11, I22, I33)),), (),
                               chainsat.Orbit("altitude_km", 500.0), roll, "rolled")


def test_three_dimensional_modal_sweep_matches_linearize_and_the_quartic() -> None:
    """A 3 x 3 grid over I11 and I22 of one body, crossing the Lagrange region, divergence
    and flutter: every sample equals chainsat.linearize(sample).modes(), its frequencies
    are the roots of the roll-yaw quartic and of pitch, and its verdict their signs."""
    base = _single_body_3d(1.0, 2.0, 2.5)
    assert base.needs_3d
    grid = {"B0.inertia_kg_m2[0]": [1.0, 2.2, 3.25], "B0.inertia_kg_m2[1]": [2.0, 1.2, 3.5]}
    ds = sweep(base, grid=grid, workers=1)
    assert ds.attrs["modes"] == "three-dimensional"
    assert ds["eigenvalue"].sizes["mode"] == 3 and bool(ds["ok"].all())
    seen = set()
    for i11 in grid["B0.inertia_kg_m2[0]"]:
        for i22 in grid["B0.inertia_kg_m2[1]"]:
            at = {"B0.inertia_kg_m2[0]": i11, "B0.inertia_kg_m2[1]": i22}
            sample = _single_body_3d(i11, i22, 2.5)
            res = chainsat.linearize(sample, warn=False).modes()
            np.testing.assert_array_equal(ds["eigenvalue"].sel(at).values, res.eigenvalues)
            np.testing.assert_array_equal(ds["growth_per_rad"].sel(at).values, res.growth)
            # closed form: pitch phi'' + 3 kp phi = 0 and s^4 + b s^2 + c = 0 (s / Omega)
            kp = (i22 - i11) / 2.5
            kr, ky = (2.5 - i11) / i22, (2.5 - i22) / i11
            s = np.concatenate([np.roots([1.0, 0.0, 3 * kp]),
                                np.roots([1.0, 0.0, 1 + 3 * kr + kr * ky, 0.0, 4 * kr * ky])])
            s = s[np.imag(s) >= 0]  # one root per mode: the upper one of each pair
            grows = np.real(s) > 1e-9
            expected = ("stable" if not grows.any() and kp > 0 and kr * ky > 0 and kr > 0
                        else "gyroscopically stable" if not grows.any()
                        else "flutter" if np.any(np.abs(np.imag(s[grows])) > 1e-9)
                        else "divergence")
            verdict = str(ds["stability"].sel(at).values)
            assert verdict == expected, (at, verdict, s)
            assert bool(ds["stable"].sel(at)) is (expected == "stable")
            freq = np.sort(np.abs(np.imag(s[np.abs(np.imag(s)) > 1e-9])))
            cyc = ds["cycles_per_orbit"].sel(at).values
            oscillating = np.sort(np.sqrt(np.clip(ds["eigenvalue"].sel(at).values, 0, None))[
                np.array(res.kinds) != "divergent"])
            np.testing.assert_allclose(oscillating, freq, rtol=1e-8)
            assert np.all(np.isnan(cyc[ds["eigenvalue"].sel(at).values < 0]))
            seen.add(verdict)
    assert {"stable", "divergence", "flutter"} <= seen


def test_modal_sweeps_call_equal_moments_neutral_in_both_routes() -> None:
    """I22 through I11 = 2 kg m^2 of one body: pitch stiffness 3 Omega^2 (I22 - I11) is
    negative, zero, positive, so the verdict is divergence, neutral (nothing restores pitch:
    not a gyroscopic hold) and stable, in the batched planar route and the three-dimensional
    one (roll-yaw stable throughout: I33 = 2.5 exceeds both)."""
    grid = {"B0.inertia_kg_m2[1]": [1.5, 2.0, 2.2]}
    expect = ["divergence", "neutral", "stable"]
    planar = chainsat.Spacecraft((chainsat.Body("B0", 50.0, (2.0, 2.0, 2.5)),), (),
                                 chainsat.Orbit("altitude_km", 500.0))
    for base, route in ((planar, "planar"), (_single_body_3d(2.0, 2.0, 2.5),
                                             "three-dimensional")):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ChainsatWarning)
            ds = sweep(base, grid=grid, workers=1, progress=False)
        assert ds.attrs["modes"] == route
        assert list(ds["stability"].values) == expect, route
        assert list(ds["stable"].values) == [False, False, True]
        neutral = ds.sel({"B0.inertia_kg_m2[1]": 2.0})
        pitch = int(np.argmin(np.abs(neutral["eigenvalue"].values)))
        assert float(neutral["eigenvalue"][pitch]) == 0.0
        assert float(neutral["growth_per_rad"][pitch]) == 0.0


def test_modal_sweep_of_a_tree_equals_per_sample_linearization() -> None:
    tree = chainsat.load(chainsat.examples.path("two_wing_hub"))
    assert not tree.is_chain
    grid = {"wing_up.mass_kg": [20.0, 40.0]}
    ds = sweep(tree, grid=grid, workers=1)
    n_dof = len(chainsat.linearize(tree, warn=False).dof_names)
    assert ds["eigenvalue"].sizes["mode"] == n_dof
    for mass in grid["wing_up.mass_kg"]:
        sample = _with_body(tree, 1, mass=mass)
        res = chainsat.linearize(sample, warn=False).modes()
        np.testing.assert_array_equal(ds["eigenvalue"].sel({"wing_up.mass_kg": mass}).values,
                                      res.eigenvalues)
        for key, ref in (("damped_cycles_per_orbit", res.damped_cycles_per_orbit),
                         ("damping_ratio", res.damping_ratio), ("growth_per_rad", res.growth)):
            np.testing.assert_array_equal(ds[key].sel({"wing_up.mass_kg": mass}).values, ref)
        assert bool(ds["stable"].sel({"wing_up.mass_kg": mass})) is res.stable


def test_a_refused_scheduler_port_is_a_one_line_model_error(table1):
    import socket

    pytest.importorskip("distributed")
    with socket.socket() as s:  # a port nobody listens on: bind, read it, close
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(OSError):  # refused before any Dask client waits for its timeout
        _probe(f"tcp://127.0.0.1:{port}")
    with pytest.raises(ModelError) as err:
        sweep(table1, grid={"B1.mass_kg": [1.0, 2.0]}, scheduler=f"tcp://127.0.0.1:{port}",
              progress=False)
    assert "scheduler" in str(err.value) and "cannot connect" in str(err.value)


def _verdict(res) -> str:
    """The sweep's name for a ModalResult's verdict."""
    bad = [res.kinds[k] for k in res.unstable_modes]
    return ("stable" if res.stable else "flutter" if "flutter" in bad
            else "divergence" if bad else "neutral" if "neutral" in res.kinds
            else "gyroscopically stable")


def _assert_sample_equals(got, res) -> None:
    """One sweep sample against chainsat.linearize(sample).modes(): the verdict, NaN patterns
    and numbers (damped frequency near critical damping, sqrt-sensitive, to 1e-6)."""
    assert str(got["stability"].values) == _verdict(res)
    assert bool(got["stable"]) is res.stable
    scale = max(1.0, float(np.abs(res.eigenvalues).max()))
    for key, ref, rtol, atol in (
            ("eigenvalue", res.eigenvalues, 1e-8, 1e-10 * scale),
            ("cycles_per_orbit", res.cycles_per_orbit, 1e-8, 1e-8),
            ("damped_cycles_per_orbit", res.damped_cycles_per_orbit, 1e-6, 1e-6 * scale**0.5),
            ("damping_ratio", res.damping_ratio, 1e-7, 1e-9),
            ("growth_per_rad", res.growth, 1e-7, 1e-9 * scale**0.5)):
        np.testing.assert_allclose(got[key].values, ref, rtol=rtol, atol=atol, err_msg=key)


@settings(max_examples=20)
@given(chains(min_bodies=2, max_bodies=3), st.floats(1e-3, 20.0), st.floats(-0.5, 0.5))
def test_planar_modal_sweep_with_dampers_off_the_vertical_equals_linearize(base, d, dy):
    """A 2 x 2 grid over the first hinge's damper and B1's mass-centre offset off the
    vertical, on random chains: every sample's verdict, undamped and damped frequencies,
    damping ratios and growth equal chainsat.linearize(sample).modes() (which solves
    M x'' + (C + G) x' + K x = 0 with the dampers and the gyroscopic G of the off-vertical
    equilibrium), and a sample without equilibrium fails in both."""
    grid = {"hinge[0].damping_N_m_s_per_rad": [0.0, d],
            "B1.c_m[1]": [base.bodies[1].c[1], base.bodies[1].c[1] + dy]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ChainsatWarning)
        ds = sweep(base, grid=grid, workers=1)
    assert ds.attrs["modes"] == "planar"
    for i, damping in enumerate(grid["hinge[0].damping_N_m_s_per_rad"]):
        for j, cy in enumerate(grid["B1.c_m[1]"]):
            at = {"hinge[0].damping_N_m_s_per_rad": i, "B1.c_m[1]": j}
            b1 = base.bodies[1]
            sample = dataclasses.replace(
                _with_body(base, 1, c=(b1.c[0], cy, b1.c[2])),
                hinges=(dataclasses.replace(base.hinges[0], damping=damping),
                        *base.hinges[1:]))
            got = ds.isel(at)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", ChainsatWarning)
                    lin = chainsat.linearize(sample, warn=False)
            except (RuntimeError, np.linalg.LinAlgError):
                assert str(got["status"].values).startswith("no equilibrium")
                continue
            assert str(got["status"].values) == "ok"
            event("G nonzero" if np.any(lin.G) else "G zero")
            _assert_sample_equals(got, lin.modes())


def _pair_toml(path: Path, k: float) -> Path:
    """Two bodies whose mass centres coincide with their hinge (l_0 = c_1 = 0), with equal
    (I22 - I11) / I33 = 0.6, on an orbit of 1.1e-3 rad/s."""
    path.write_text(f"""name = "pair"
[orbit]
rate_rad_s = 0.0011
[[body]]
name = "B0"
mass_kg = 200.0
inertia_kg_m2 = [1000.0, 1600.0, 1000.0]
l_m = [0.0, 0.0, 0.0]
[[body]]
name = "B1"
mass_kg = 50.0
inertia_kg_m2 = [100.0, 340.0, 400.0]
c_m = [0.0, 0.0, 0.0]
[[hinge]]
stiffness_N_m_per_rad = {k!r}
""")
    return path


def test_cli_modal_sweep_of_a_damped_hinge_against_the_characteristic_polynomial(tmp_path,
                                                                                 capsys):
    """``chainsat sweep --analysis modes`` over the damper of one hinge. By hand: with
    l_0 = c_1 = 0 nothing translates, so I33_p theta_p'' + 3 Omega^2 (I22_p - I11_p) theta_p
    = -+(k q + d q'), q = theta_1 - theta_0; with (I22 - I11) / I33 = r for both bodies the
    rigid mode theta_0 = theta_1 swings at sqrt(3 r) cycles per orbit undamped, and
    q'' + d mu q' + (3 r Omega^2 + k mu) q = 0 (mu = 1/I33_0 + 1/I33_1) gives the other:
    w_n^2 = 3 r Omega^2 + k mu, zeta = d mu / (2 w_n), roots -d mu / 2 +- i w_n sqrt(1 -
    zeta^2), overdamped beyond zeta = 1."""
    omega, r, k, mu = 1.1e-3, 0.6, 2e-4, 1 / 1000 + 1 / 400
    wn = np.sqrt(3 * r * omega**2 + k * mu)
    dampers = [0.0, 0.1, 0.95 * 2 * wn / mu, 4.0 * 2 * wn / mu]
    out = tmp_path / "pair.nc"
    code = main(["sweep", str(_pair_toml(tmp_path / "pair.toml", k)), "--grid",
                 "hinge[0].damping_N_m_s_per_rad=" + ",".join(repr(float(x)) for x in dampers),
                 "--out", str(out), "--workers", "1", "--no-progress"])
    assert code == 0
    assert "4 samples, 0 failed, 4 stable" in capsys.readouterr().out
    ds = xr.load_dataset(out)
    for i, d in enumerate(dampers):
        got = ds.isel({"hinge[0].damping_N_m_s_per_rad": i})
        zeta = d * mu / (2 * wn)
        s = np.roots([1.0, d * mu, wn**2]) / omega  # roots per radian of orbit
        np.testing.assert_allclose(got["eigenvalue"], [3 * r, (wn / omega) ** 2], rtol=1e-12)
        np.testing.assert_allclose(got["cycles_per_orbit"], [np.sqrt(3 * r), wn / omega],
                                   rtol=1e-12)
        np.testing.assert_allclose(got["damped_cycles_per_orbit"],
                                   [np.sqrt(3 * r), np.abs(s.imag).max()], rtol=1e-9,
                                   atol=1e-12)
        np.testing.assert_allclose(got["damping_ratio"], [0.0, zeta], rtol=1e-9, atol=1e-12)
        # growth: the leading root (-zeta w_n underdamped, the slower real root overdamped)
        np.testing.assert_allclose(got["growth_per_rad"], [0.0, s.real.max()],
                                   rtol=1e-9, atol=1e-12)
        assert str(got["stability"].values) == "stable"
    assert ds["damped_cycles_per_orbit"].values[3, 1] == 0.0  # overdamped: no oscillation


def test_single_body_pitch_sweep_against_the_closed_form() -> None:
    """One body, no damper: pitch at sqrt(3 (I22 - I11) / I33) cycles per orbit while
    I22 > I11, divergence growing at sqrt(3 (I11 - I22) / I33) per radian beyond."""
    body = chainsat.Body("B0", 50.0, (1.0, 2.0, 2.5))
    sc = chainsat.Spacecraft((body,), (), chainsat.Orbit("altitude_km", 500.0))
    grid = {"B0.inertia_kg_m2[0]": [0.5, 1.0, 1.5, 2.2, 2.4]}
    ds = sweep(sc, grid=grid, workers=1)
    assert ds.attrs["modes"] == "planar"
    for i11 in grid["B0.inertia_kg_m2[0]"]:
        got = ds.sel({"B0.inertia_kg_m2[0]": i11})
        lam = 3 * (2.0 - i11) / 2.5
        np.testing.assert_allclose(got["eigenvalue"], [lam], rtol=1e-12)
        if lam > 0:
            assert str(got["stability"].values) == "stable"
            np.testing.assert_allclose(got["damped_cycles_per_orbit"], [np.sqrt(lam)],
                                       rtol=1e-12)
            np.testing.assert_allclose(got["growth_per_rad"], [0.0], atol=0)
        else:
            assert str(got["stability"].values) == "divergence"
            assert np.isnan(got["damped_cycles_per_orbit"].values).all()
            np.testing.assert_allclose(got["growth_per_rad"], [np.sqrt(-lam)], rtol=1e-12)


@pytest.mark.parametrize("path,expected", [
    ("hub.inertia[0]", "body hub has no numeric field 'inertia'; did you mean inertia_kg_m2?"),
    ("hub-instrument.stifness_N_m_per_rad", "did you mean stiffness_N_m_per_rad?"),
    ("orbit.altitude", "did you mean altitude_km?"),
    ("hub.name", "has no numeric field 'name'"),
])
def test_a_bad_field_is_refused_before_any_sample_runs(path, expected, tmp_path, capsys):
    out = tmp_path / "s.nc"
    code = main(["-q", "sweep", "hub_gimbal", "--vary", f"{path}=uniform(1,2)", "--samples",
                 "5", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and expected in err, err
    assert not out.exists()


def test_a_sweep_whose_samples_all_fail_exits_non_zero(tmp_path, capsys):
    out = tmp_path / "s.nc"
    code = main(["-q", "sweep", str(TABLE1), "--grid", "B1.mass_kg=-3:-1:3", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 3 and "every sample failed" in captured.err
    assert "3 samples, 3 failed" in captured.out and out.exists()  # the reasons are kept
    code = main(["-q", "sweep", str(TABLE1), "--grid", "B1.mass_kg=-3,30", "--out", str(out)])
    assert code == 0  # one sample ran: the sweep did its job


def test_no_progress_bar_into_a_log(tmp_path, capfd):
    out = tmp_path / "s.nc"  # stderr here is a pipe, not a terminal
    assert main(["-q", "sweep", str(TABLE1), "--grid", "B1.mass_kg=20,30", "--out",
                 str(out)]) == 0
    err = capfd.readouterr().err
    assert "sample" not in err and "\r" not in err, err

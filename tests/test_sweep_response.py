"""The sweep's response analysis: ensembles equal the per-sample path; cheap samples equal the
model-file reader's; three-dimensional models respond through simulate_spatial."""

from __future__ import annotations

import copy
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import chainsat
from chainsat import fast
from chainsat.errors import ChainsatWarning, ModelError
from chainsat.fast.workspace import pack
from chainsat.io import model_file
from chainsat.sweep import Options, _draw, _initial_state, _set, run_chunk, sweep
from chainsat.sweep_response import build_samples

ROOT = Path(__file__).resolve().parents[1]
TABLE1 = ROOT / "examples" / "table1.toml"
VARY = {"B1.mass_kg": ("normal", 30.0, 12.0), "B3.inertia_kg_m2[2]": ("normal", 2400.0, 200.0),
        "B2.l_m[1]": ("normal", 0.0, 0.1), "hinge[1].stiffness_N_m_per_rad": ("normal", 0.0, 1e-3),
        "initial.phi_deg[0]": ("normal", 2.5, 1.0),
        "initial.dphi_dtheta[4]": ("normal", 0.0, 0.01)}


@pytest.fixture(scope="module")
def doc():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ChainsatWarning)
        return model_file.to_dict(chainsat.load(TABLE1))


def _reader(doc, names, row):
    d = copy.deepcopy(doc)
    for name, v in zip(names, row, strict=True):
        _set(d, name, float(v))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ChainsatWarning)
        return model_file.from_dict(d)


def _one_by_one(doc, names, values, options):
    """The response of each sample as the sweep computed it before ensembles: the reader,
    then chainsat.fast.integrate, then numpy peaks."""
    k, n = len(values), len(doc["body"])
    status = ["ok"] * k
    peak_abs, peak_rel = np.full((k, n), np.nan), np.full((k, n), np.nan)
    for i in range(k):
        try:
            sc = _reader(doc, names, values[i])
        except ModelError as err:
            status[i] = f"invalid model: {err}"
            continue
        nt = max(2, round(options.orbits * options.samples_per_orbit) + 1)
        t = np.linspace(0.0, options.orbits * sc.orbit.period, nt)
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                y0 = _initial_state(sc)
            y, code, message = fast.integrate(sc.arrays, y0, t, options.rtol, options.atol,
                                              True, None, None)
        except ModelError as err:
            status[i] = f"invalid input: {err}"
            continue
        if code != 0:
            status[i] = f"integration failed: {message}"
            continue
        theta = y[:, :n]
        peak_abs[i] = np.degrees(np.max(np.abs(theta), axis=0))
        peak_rel[i] = np.degrees(np.max(np.abs(np.diff(theta, axis=1, prepend=0.0)), axis=0))
    return status, peak_abs, peak_rel


@pytest.mark.parametrize("vary", [VARY, {**VARY, "orbit.altitude_km": ("uniform", 300, 900)}])
def test_chunk_equals_one_by_one(doc, vary) -> None:
    # normal masses and stiffnesses below zero are invalid samples, recorded with the reader's
    # reason; an orbit parameter sends every sample through the reader (its own period)
    names = list(vary)
    values = _draw(vary, 30, 11)
    options = Options(("response",), 1.5, 40)
    out = run_chunk(doc, names, values, options)
    status, peak_abs, peak_rel = _one_by_one(doc, names, values, options)
    assert list(out["status"]) == status
    assert 0 < sum(s != "ok" for s in status) < len(status)
    np.testing.assert_array_equal(out["peak_abs_deg"], peak_abs)
    np.testing.assert_array_equal(out["peak_rel_deg"], peak_rel)
    assert np.all(np.isnan(out["peak_euler_deg"]))


def test_overflowing_initial_state_refused_as_before(doc) -> None:
    # finite rates the reader accepts, whose outward sums overflow to inf
    names = ["initial.dphi_dtheta[0]", "initial.dphi_dtheta[1]"]
    values = np.array([[0.0, 0.0], [1.5e308, 1.5e308]])
    options = Options(("response",), 0.2, 20)
    out = run_chunk(doc, names, values, options)
    status, peak_abs, _ = _one_by_one(doc, names, values, options)
    assert list(out["status"]) == status
    assert status[0] == "ok" and status[1].startswith("invalid input: y0")
    np.testing.assert_array_equal(out["peak_abs_deg"], peak_abs)


def test_failed_integration_worded_as_before(doc) -> None:
    names = ["initial.dphi_dtheta[0]"]
    values = np.array([[0.0], [40.0]])
    # tolerances no step can meet: every sample fails, worded as chainsat.fast.integrate does
    options = Options(("response",), 1.0, 20, rtol=1e-300, atol=1e-300)
    out = run_chunk(doc, names, values, options)
    status, peak_abs, _ = _one_by_one(doc, names, values, options)
    assert list(out["status"]) == status
    assert all(s.startswith("integration failed: ") and "stopped after output t" in s
               for s in status)
    np.testing.assert_array_equal(out["peak_abs_deg"], peak_abs)


_values = st.one_of(st.floats(-1e3, 1e4, allow_nan=False), st.sampled_from(
    [0.0, -0.0, 1e-6, 1e-12, 9e-13, 1e12, 1.1e12, 1e15, 1e24, 2e24, 1e6, -1e6, 1.5e6, 1e300]))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(_values, _values, _values, _values, _values, _values),
                min_size=2, max_size=6))
def test_cheap_samples_equal_the_reader(doc, rows) -> None:
    # every value the reader rejects, and only those, is rejected with its words; accepted
    # samples have the reader's arrays and initial state exactly
    names = list(VARY)
    values = np.array(rows, dtype=float)
    built = build_samples(doc, names, values)
    j = 0
    for i, row in enumerate(values):
        try:
            sc = _reader(doc, names, row)
        except ModelError as err:
            assert built.status[i] == f"invalid model: {err}"
            assert not built.planar[i]
            continue
        assert built.status[i] == "ok" and built.planar[i]
        np.testing.assert_array_equal(built.props[j], pack(sc.arrays))
        np.testing.assert_array_equal(built.y0()[j], _initial_state(sc))
        assert built.omega[j] == sc.orbit.rate and built.period[j] == sc.orbit.period
        j += 1
    assert j == built.props.shape[0]


def test_cheap_samples_skip_the_reader(doc) -> None:
    values = _draw(VARY, 400, 5)
    values[:, [0, 3]] = np.abs(values[:, [0, 3]]) + 1.0  # all valid
    built = build_samples(doc, list(VARY), values)
    assert built.fast == 399  # all but the template
    assert all(s == "ok" for s in built.status)


def test_sweep_on_threads_equals_processes(doc) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ChainsatWarning)
        sc = chainsat.load(TABLE1)
    kwargs = {"vary": {"B1.mass_kg": ("normal", 30.0, 3.0)}, "samples": 9, "seed": 2,
              "analysis": "response", "orbits": 1.0, "samples_per_orbit": 30}
    threads = sweep(sc, **kwargs)  # one process, numba threads over the samples
    one = sweep(sc, workers=1, chunk=2, **kwargs)
    import xarray as xr

    xr.testing.assert_identical(threads, one)
    assert "peak_pitch_deg" not in threads


def test_three_dimensional_response() -> None:
    # Table 1 with its first hinge made universal (t3 then t2): the model needs three
    # dimensions, but from the planar initial state the motion stays in the orbit plane, so
    # the pitch of every body is its planar absolute angle and roll and yaw stay zero.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ChainsatWarning)
        planar = chainsat.load(TABLE1)
        d = model_file.to_dict(planar)
        d["hinge"][0] = {"kind": "universal", "axes": [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]}
        spatial = model_file.from_dict(d)
    assert spatial.needs_3d
    kwargs = {"vary": {"initial.phi_deg[1]": ("uniform", 1.0, 4.0)}, "samples": 3, "seed": 1,
              "analysis": "response", "orbits": 0.5, "samples_per_orbit": 40, "rtol": 1e-10}
    ds3 = sweep(spatial, **kwargs)
    ds2 = sweep(planar, **kwargs)
    assert ds3["ok"].all() and "peak_abs_deg" not in ds3
    np.testing.assert_allclose(ds3["peak_pitch_deg"], ds2["peak_abs_deg"], rtol=0, atol=1e-6)
    assert float(ds3["peak_roll_deg"].max()) < 1e-6
    assert float(ds3["peak_yaw_deg"].max()) < 1e-6

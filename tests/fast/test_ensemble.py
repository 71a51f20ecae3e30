"""Ensembles: every run equals chainsat.fast.integrate of the same run, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from chainsat import fast
from chainsat.errors import ModelError
from chainsat.fast.ensemble import Ensemble, integrate_many
from tests.strategies import chains


def _states(rng, arrays, R):
    n = arrays.n
    return np.hstack([rng.normal(0.0, 0.05, (R, n)), rng.normal(0.0, 0.1, (R, n)) * arrays.omega])


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(chains(min_bodies=1, max_bodies=6), st.integers(1, 5), st.integers(0, 2**32 - 1),
       st.sampled_from(["auto", "recursive", "dense"]), st.booleans())
def test_runs_equal_one_by_one(sc, R, seed, formulation, torques) -> None:
    # Different chains (scaled masses and moments), states, torques; shared output times.
    rng = np.random.default_rng(seed)
    base = sc.arrays
    n = base.n
    chains_ = []
    for _ in range(R):
        s = rng.uniform(0.8, 1.25, n)
        chains_.append(type(base)(m=base.m * s, I33=base.I33 * s, Ip=base.Ip * s[:, None, None],
                                  l=base.l, c=base.c, k=base.k, d=base.d, omega=base.omega))
    y0 = _states(rng, base, R)
    bt = rng.normal(0.0, 1e-4, (R, n)) if torques else None
    ht = rng.normal(0.0, 1e-4, (R, n)) if torques else None
    t = np.linspace(0.0, 2 * 2 * np.pi / base.omega, 81)
    res = integrate_many(Ensemble.from_arrays(chains_, y0), t, 1e-9, 1e-12,
                         body_torque=bt, hinge_torque=ht, formulation=formulation,
                         trajectories=True)
    for r in range(R):
        y, status, _ = fast.integrate(chains_[r], y0[r], t, 1e-9, 1e-12, True,
                                      None if bt is None else bt[r],
                                      None if ht is None else ht[r], formulation=formulation)
        assert status == res.status[r] == 0
        np.testing.assert_array_equal(res.y[r], y)
        np.testing.assert_array_equal(res.y_end[r], y[-1])
        theta = y[:, :n]
        # the peaks are those numpy finds in the trajectory
        np.testing.assert_array_equal(res.peak_abs[r], np.max(np.abs(theta), axis=0))
        np.testing.assert_array_equal(
            res.peak_rel[r], np.max(np.abs(np.diff(theta, axis=1, prepend=0.0)), axis=0))


def test_own_output_times_and_failures() -> None:
    from tests.strategies import make_chain

    rng = np.random.default_rng(7)
    sc = make_chain([300.0, 30.0, 30.0], [np.diag([1e3, 1e4, 1.2e4])] + [np.diag(
        [100.0, 1000.0, 1200.0])] * 2, [(0.75, 0.0), (1.5, 0.0), (0.0, 0.0)],
        [(0.0, 0.0), (0.75, 0.0), (0.75, 0.0)])
    arrays = sc.arrays
    R = 4
    y0 = _states(rng, arrays, R)
    period = 2 * np.pi / arrays.omega
    t = np.array([np.linspace(0.0, (r + 1) * period, 31) for r in range(R)])
    ens = Ensemble.from_arrays([arrays] * R, y0)
    res = integrate_many(ens, t, 1e-10, 1e-12, formulation="recursive", max_steps=40,
                         trajectories=True)
    for r in range(R):
        y, status, _ = fast.integrate(arrays, y0[r], t[r], 1e-10, 1e-12,
                                      formulation="recursive", max_steps=40)
        assert res.status[r] == status
        assert res.rows[r] == len(y)
        np.testing.assert_array_equal(res.y[r, :len(y)], y)
        assert np.all(np.isnan(res.y[r, len(y):]))
    assert np.any(res.status == -2)  # the step limit is reached by the longer runs
    assert "steps" in res.message(int(np.flatnonzero(res.status == -2)[0]))


def test_threads_and_blocks_do_not_change_results() -> None:
    from tests.strategies import make_chain

    sc = make_chain([100.0, 20.0, 20.0, 20.0], [np.diag([50.0, 400.0, 420.0])] * 4,
                    [(1.0, 0.1)] * 4, [(0.5, 0.0)] * 4)
    R = 12
    y0 = _states(np.random.default_rng(3), sc.arrays, R)
    ens = Ensemble.from_arrays([sc.arrays] * R, y0)
    t = np.linspace(0.0, 3 * 2 * np.pi / sc.arrays.omega, 61)
    one = integrate_many(ens, t, threads=1, block_seconds=0.0)  # one run per call
    two = integrate_many(ens, t, threads=2)
    np.testing.assert_array_equal(one.peak_abs, two.peak_abs)
    np.testing.assert_array_equal(one.y_end, two.y_end)
    np.testing.assert_array_equal(one.nfev, two.nfev)


def test_checked_once_outside() -> None:
    from tests.strategies import make_chain

    sc = make_chain([10.0, 1.0], [np.eye(3)] * 2, [(1.0, 0.0)] * 2, [(0.5, 0.0)] * 2)
    ens = Ensemble.from_arrays([sc.arrays], np.zeros((1, 4)))
    t = np.linspace(0.0, 100.0, 5)
    for kwargs, field in (({"t_eval": t[::-1]}, "t_eval"), ({"rtol": -1.0}, "rtol"),
                          ({"atol": np.ones(3)}, None), ({"formulation": "x"}, "formulation"),
                          ({"body_torque": np.ones(3)}, "body_torque")):
        args = {"t_eval": t, **kwargs}
        with pytest.raises((ModelError, ValueError)) as err:
            integrate_many(ens, **args)
        if field is not None:
            assert err.value.field == field
    with pytest.raises(ModelError):
        integrate_many(Ensemble(ens.props, ens.omega, np.full((1, 4), np.nan)), t)
    with pytest.raises(ModelError):
        Ensemble.from_arrays([sc.arrays, make_chain([1.0], [np.eye(3)], [(0, 0)], [(0, 0)]
                                                    ).arrays], np.zeros((2, 4)))


def test_result_views() -> None:
    from tests.strategies import make_chain

    sc = make_chain([10.0, 1.0], [np.eye(3)] * 2, [(1.0, 0.0)] * 2, [(0.5, 0.0)] * 2)
    y0 = np.array([[0.1, 0.2, 0.0, 0.0], [0.0, -0.1, 0.0, 0.0]])
    res = integrate_many(Ensemble.from_arrays([sc.arrays] * 2, y0),
                         np.linspace(0.0, 2 * np.pi / sc.arrays.omega, 11))
    assert repr(res) == f"<EnsembleResult 2 runs, 2 ok, {res.elapsed:.3g} s>"
    assert "2 runs" in res._repr_html_()
    ds = res.to_xarray()
    np.testing.assert_array_equal(ds["peak_abs_deg"].values, np.degrees(res.peak_abs))
    df = res.to_pandas()
    assert list(df["status"]) == [0, 0] and df.shape == (2, 3 + 2 * 2)
    # the largest angle seen includes the initial one
    assert np.all(res.peak_abs >= np.abs(y0[:, :2]))

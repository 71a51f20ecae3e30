"""The user path scales: O(N) post-processing, lazy hinge loads, backend="auto"."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import chainsat
from chainsat.dynamics import exact, recursive
from chainsat.simulation import Inputs, Solver, hinge_loads, simulate
from tests.strategies import chains

HAVE_FAST = importlib.util.find_spec("numba") is not None


def _boom(bodies: int, stiffness: float = 50.0) -> chainsat.Spacecraft:
    """examples/long_boom.py's boom (copied: examples is not a package)."""
    parts = [chainsat.Body("hub", 300.0, (1000.0, 10000.0, 12000.0), (0.75, 0.0, 0.0))]
    parts += [chainsat.Body(f"S{k}", 30.0, (100.0, 1000.0, 1200.0), (1.5, 0.0, 0.0),
                            (0.75, 0.0, 0.0)) for k in range(1, bodies)]
    hinges = [chainsat.Hinge(stiffness, 0.0) for _ in range(bodies - 1)]
    phi = np.zeros(bodies)
    phi[-1] = np.radians(1.0)
    return chainsat.Spacecraft(tuple(parts), tuple(hinges), chainsat.Orbit("altitude_km", 400.0),
                               chainsat.InitialState(tuple(phi), tuple(np.zeros(bodies))),
                               name="long_boom")


@settings(max_examples=40, deadline=None)
@given(chain=chains(min_bodies=1, max_bodies=7, full_inertia=True),
       seed=st.integers(0, 2**32 - 1))
def test_recursive_jacobi_equals_dense_random_chains(chain, seed):
    rng = np.random.default_rng(seed)
    n, w = chain.n_bodies, chain.orbit.rate
    theta = rng.uniform(-3.0, 3.0, (4, n))
    dtheta = rng.uniform(-2.0, 2.0, (4, n)) * w
    pm = exact.PlanarModel.from_arrays(chain.arrays)
    ref = exact.jacobi_integral(pm, theta, dtheta)
    got = recursive.jacobi_integral(chain.arrays, theta, dtheta)
    # round-off of the largest term (|V|, T or the springs), not of their sum
    P, _ = exact.coupling(pm, theta)
    scale = (np.max(np.abs(exact.potential(pm, theta)))
             + np.max(np.abs(P)) * np.max(dtheta**2) * n * n
             + np.sum(chain.arrays.I33) * np.max(dtheta**2)
             + np.sum(chain.arrays.k) * 36.0 + 1e-300)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * scale)
    one = recursive.jacobi_integral(chain.arrays, theta[0], dtheta[0])
    assert isinstance(one, float) and abs(one - ref[0]) <= 1e-12 * scale


def _newton_euler_dense(arrays, theta, dtheta, ddtheta, quadratic):
    """The former O(N^2) Newton-Euler route through the vectors v_pk (reference)."""
    J = np.array([[0.0, -1.0], [1.0, 0.0]])
    w = arrays.omega
    v = exact.mass_centre_vectors(arrays.m, arrays.l, arrays.c)
    cs, sn = np.cos(theta), np.sin(theta)
    rot = np.stack([np.stack([cs, -sn], -1), np.stack([sn, cs], -1)], -2)
    Rv = np.einsum("tkab,pkb->tpka", rot, v)
    JRv = Rv @ J.T
    e = Rv.sum(axis=2)
    de = np.einsum("tk,tpka->tpa", dtheta, JRv)
    dde = np.einsum("tk,tpka->tpa", ddtheta, JRv)
    if quadratic:
        dde = dde - np.einsum("tk,tpka->tpa", dtheta**2, Rv)
    acc = dde + 2.0 * w * de @ J.T
    acc[..., 0] -= 3.0 * w**2 * e[..., 0]
    per_body = arrays.m[None, :, None] * acc
    return np.cumsum(per_body[:, ::-1], axis=1)[:, ::-1][:, 1:]


@settings(max_examples=30, deadline=None)
@given(chain=chains(min_bodies=2, max_bodies=7), seed=st.integers(0, 2**32 - 1),
       quadratic=st.booleans())
def test_linear_time_newton_euler_equals_dense_route(chain, seed, quadratic):
    rng = np.random.default_rng(seed)
    n, w = chain.n_bodies, chain.orbit.rate
    th = rng.uniform(-3.0, 3.0, (3, n))
    dth = rng.uniform(-1.0, 1.0, (3, n)) * w
    ddth = rng.uniform(-1.0, 1.0, (3, n)) * w**2
    ref = _newton_euler_dense(chain.arrays, th, dth, ddth, quadratic)
    got = hinge_loads.newton_euler_forces(chain.arrays, th, dth, ddth, quadratic)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-11 * (np.max(np.abs(ref)) + 1e-300))


@pytest.mark.skipif(not HAVE_FAST, reason="numba not installed")
def test_auto_backend_choice_is_recorded(table1):
    res = simulate(table1, 0.2, progress=False)
    assert res.settings["backend"] == "compiled"
    assert res.settings["backend_requested"] == "auto"
    assert res.settings["formulation"] in ("recursive", "dense")
    for kw in ({"inputs": Inputs(lambda t: [0.0] * 5)}, {"solver": Solver(method="RK45")},
               {"model": "inverse-square"}, {"model": "linear"},
               {"solver": Solver(max_step=100.0)},
               {"model": "paper", "paper_route": "literal"}):
        kw = dict(kw)
        model = kw.pop("model", "exact")
        other = simulate(table1, 0.05, model, progress=False, **kw)
        assert other.settings["backend"] == "scipy", kw
    ds = res.to_xarray()
    assert ds.attrs["backend"] == "compiled" and ds.attrs["backend_requested"] == "auto"


@pytest.mark.skipif(not HAVE_FAST, reason="numba not installed")
@pytest.mark.parametrize("model", ["exact", "paper"])
def test_auto_equals_scipy_and_formulations_agree(table1, model):
    ref = simulate(table1, 0.3, model, solver=Solver(backend="scipy"), progress=False)
    for form in ("recursive", "dense"):
        res = simulate(table1, 0.3, model, solver=Solver(formulation=form), progress=False)
        assert res.settings["formulation"] == form
        np.testing.assert_allclose(res.phi, ref.phi, rtol=0, atol=1e-9)
        # post-processing is the same O(N) route whatever integrated the states
        np.testing.assert_allclose(res.ddphi_abs, ref.ddphi_abs, rtol=0,
                                   atol=1e-6 * np.max(np.abs(ref.ddphi_abs)))
    with pytest.raises(chainsat.ModelError, match="formulation"):
        simulate(table1, 0.1, model, solver=Solver(formulation="sparse"))


def test_postprocessing_matches_dense_model_along_trajectory(table1):
    res = simulate(table1, 0.3, "exact", inputs=Inputs([1e-4, 0, 0, 0, 0], [0, 0, 2e-5, 0, 0]),
                   solver=Solver(backend="scipy"), progress=False)
    pm = exact.PlanarModel.from_arrays(table1.arrays)
    hinge = np.pad(res.hinge_torque + res.spring_damper_torque, ((0, 0), (1, 0)))  # B0: none
    q = exact.generalized_forces(res.body_torque, hinge)
    acc = exact.accelerations(pm, res.phi_abs, res.dphi_abs, q)
    np.testing.assert_allclose(res.ddphi_abs, acc, rtol=0, atol=1e-12 * np.max(np.abs(acc)))
    h = exact.jacobi_integral(pm, res.phi_abs, res.dphi_abs)
    np.testing.assert_allclose(res.jacobi(), h, rtol=1e-12)


def test_hinge_loads_lazy_by_size(table1):
    res = simulate(table1, 0.05, progress=False)
    assert "hinge_force_t1_eq31" in res.to_xarray()
    assert "hinge_force_t1_eq31" not in res.to_xarray(hinge_loads=False)
    big = simulate(_boom(13), 0.05, progress=False)
    ds = big.to_xarray()
    assert "hinge_force_t1_eq31" not in ds and "jacobi" in ds
    forced = big.to_xarray(hinge_loads=True)
    assert forced["hinge_force_t2_newton_euler"].shape == (len(big.t), 12)


@pytest.mark.skipif(not HAVE_FAST, reason="numba not installed")
def test_500_body_boom_user_path_is_quick(tmp_path):
    res = simulate(_boom(500), 0.05, progress=False)
    assert res.complete and res.settings["backend"] == "compiled"
    assert res.settings["formulation"] == "recursive"
    assert np.all(np.isfinite(res.ddphi_abs)) and np.all(np.isfinite(res.jacobi()))
    assert res.jacobi_drift() < 1e-6
    res.to_netcdf(tmp_path / "boom.nc")
    assert (tmp_path / "boom.nc").stat().st_size > 0


@pytest.mark.skipif(not HAVE_FAST, reason="numba not installed")
@pytest.mark.filterwarnings("ignore:.*the last body has no outboard hinge")  # as in the example
def test_cli_backend_formulation_and_hinge_loads_in_out(tmp_path, capsys):
    import xarray as xr

    from chainsat.cli import main
    from chainsat.io.model_file import save

    model = tmp_path / "boom.toml"
    save(_boom(13), model)
    nc = tmp_path / "a.nc"
    assert main(["simulate", str(model), "--orbits", "0.05", "--out", str(nc),
                 "--formulation", "dense", "--no-progress"]) == 0
    with xr.open_dataset(nc) as ds:
        assert ds.attrs["backend"] == "compiled" and ds.attrs["formulation"] == "dense"
        assert "hinge_force_t1_eq31" not in ds
    nc2 = tmp_path / "b.nc"
    assert main(["simulate", str(model), "--orbits", "0.05", "--out", str(nc2),
                 "--backend", "scipy", "--hinge-loads", "--no-progress"]) == 0
    with xr.open_dataset(nc2) as ds:
        assert ds.attrs["backend"] == "scipy" and "hinge_force_t1_eq31" in ds
    capsys.readouterr()


@pytest.mark.skipif(not HAVE_FAST, reason="the compiled backend needs numba")
def test_a_compiled_planar_run_builds_no_n_by_n_matrix(monkeypatch):
    from chainsat.dynamics import planar_equations as pe
    from chainsat.dynamics.linearization import equilibrium

    boom = _boom(40)
    small = _boom(6)
    bent = chainsat.Spacecraft(  # mass centres off the axes: the rest is off the vertical
        tuple(chainsat.Body(b.name, b.mass, b.inertia, b.l, (b.c[0], 0.2 * (k > 0), 0.0))
              for k, b in enumerate(small.bodies)), small.hinges, small.orbit)
    assert pe.vertical_is_equilibrium(boom.arrays)
    assert not pe.vertical_is_equilibrium(bent.arrays)
    # the rest energy by the recursion equals the dense formula (Eq. 4's potential) at the
    # equilibrium, on the vertical and off it
    for sc, theta_eq in ((boom, np.zeros(40)), (bent, np.cumsum(equilibrium(bent)))):
        n = sc.n_bodies
        dense = exact.jacobi_integral(exact.PlanarModel.from_arrays(sc.arrays), theta_eq,
                                      np.zeros(n))
        assert pe.rest_energy(sc) == pytest.approx(dense, rel=1e-12)
    h_eq = pe.rest_energy(boom)

    def refuse(*args, **kwargs):
        raise AssertionError("an N x N matrix was built")

    monkeypatch.setattr(exact.PlanarModel, "from_arrays", refuse)
    monkeypatch.setattr(exact, "relative_to_absolute", refuse)
    res = simulate(boom, chainsat.OutputTimes(0.05, 40), solver=Solver(backend="compiled"))
    assert res.status == "complete"
    assert res.jacobi_reference == h_eq
    # at rest in the equilibrium the excitation energy is zero to round-off
    rest = simulate(boom.with_initial(chainsat.InitialState(tuple(np.zeros(40)),
                                                            tuple(np.zeros(40)))),
                    chainsat.OutputTimes(0.01, 4), solver=Solver(backend="compiled"))
    np.testing.assert_allclose(rest.jacobi() - rest.jacobi_reference, 0.0,
                               atol=1e-12 * abs(h_eq))

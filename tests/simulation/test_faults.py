"""Bad input, failing integrations, Ctrl-C, atomic output and the progress bar."""

from __future__ import annotations

import numpy as np
import pytest

from chainsat.errors import ModelError, SimulationError
from chainsat.io.model_file import loads
from chainsat.model import InitialState
from chainsat.simulation import Inputs, OutputTimes, Solver, simulate


def _after(sc, orbits: float, value):
    """A feedback torque that is zero until ``orbits`` and then returns/raises ``value``."""
    t_fail = orbits * sc.orbit.period

    def torque(t: float, phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
        if t > t_fail:
            if isinstance(value, BaseException):
                raise value
            return np.full(sc.n_bodies, value)
        return np.zeros(sc.n_bodies)

    return torque


def test_non_finite_torque_raises_with_partial_result(table1):
    with pytest.raises(SimulationError) as info:
        simulate(table1, 2, "exact", inputs=Inputs(_after(table1, 0.3, np.nan)), progress=False)
    err = info.value
    part = err.partial
    assert part is not None and not part.complete and part.status == "failed"
    assert "not finite" in str(err) and "orbits" in str(err) and "phi_abs_deg" in str(err)
    # every sample up to the failure is kept, none after it
    assert part.orbits[-1] <= 0.3 + 1e-9
    assert part.orbits[-1] > 0.25 and len(part.t) >= 50
    assert np.all(np.isfinite(part.phi))
    ds = part.to_xarray(hinge_loads=False)
    assert ds.attrs["complete"] == 0 and ds.attrs["status"] == "failed"


def test_ctrl_c_returns_partial_result_marked_incomplete(table1):
    res = simulate(table1, 2, "exact", inputs=Inputs(_after(table1, 0.4, KeyboardInterrupt())),
                   progress=False)
    assert not res.complete and res.status == "interrupted"
    assert 0.35 < res.orbits[-1] <= 0.4 + 1e-9
    assert "interrupted" in res.message


@pytest.mark.parametrize(("kwargs", "field"), [
    (lambda: {"model": "newtonian"}, "model"),
    (lambda: {"times": OutputTimes(-1.0)}, "orbits"),
    (lambda: {"solver": Solver(rtol=0.0)}, "rtol"),
    (lambda: {"solver": Solver(method="Euler")}, "method"),
    (lambda: {"initial": InitialState((0.1, 0.2), (0.0, 0.0))}, "initial.phi"),
    (lambda: {"inputs": Inputs([1.0, 2.0])}, "body_torque"),
    (lambda: {"inputs": Inputs(hinge_torque=[0, 0, 0, 0, np.inf])}, "hinge_torque"),
    (lambda: {"inputs": Inputs(lambda t, p, dp: [0.0])}, "body_torque"),
    (lambda: {"solver": Solver(backend="gpu")}, "backend"),
    (lambda: {"times": OutputTimes(t=(0.0, 10.0, 5.0))}, "t"),
])
def test_bad_arguments_name_the_field(table1, kwargs, field):
    with pytest.raises(ModelError) as info:
        simulate(table1, **{"times": 0.1, **kwargs()})
    assert info.value.field == field
    assert "\n" not in str(info.value)


def test_modal_solution_needs_constant_torques(table1):
    with pytest.raises(ModelError, match="constant torques"):
        simulate(table1, 0.1, "linear", inputs=Inputs(lambda t: [0] * 5), linear_solution="modal")


def test_compiled_backend_matches_scipy_or_says_why(table1):
    try:
        import chainsat.fast
    except ImportError:
        with pytest.raises(ModelError, match=r"chainsat\.fast"):
            simulate(table1, 0.5, solver=Solver(backend="compiled"), progress=False)
        return
    hinges = tuple(chainsat.Hinge(stiffness=0.02, damping=3.0) for _ in range(4))
    sc = chainsat.Spacecraft(table1.bodies, hinges, table1.orbit, table1.initial)
    inputs = Inputs([1e-4, 0, 0, 0, 0], [0, 0, 2e-5, 0, 0])
    for model in ("exact", "paper"):
        ref = simulate(sc, 0.5, model, inputs=inputs, solver=Solver(rtol=1e-12), progress=False)
        fast = simulate(sc, 0.5, model, inputs=inputs,
                        solver=Solver(rtol=1e-12, backend="compiled"), progress=False)
        np.testing.assert_allclose(fast.phi, ref.phi, rtol=0, atol=1e-9)
    with pytest.raises(ModelError, match="constant torques"):
        simulate(sc, 0.5, inputs=Inputs(lambda t: [0] * 5), solver=Solver(backend="compiled"))


def test_initial_conditions_absolute_and_rad_per_s(table1):
    w = table1.orbit.rate
    phi_abs = np.radians([1.0, 2.0, -1.0, 0.5, 3.0])
    rate_abs = np.array([0.01, -0.02, 0.0, 0.03, 0.0]) * w
    res = simulate(table1, 0.05,
                   initial=InitialState(tuple(phi_abs), tuple(rate_abs / w), absolute=True),
                   progress=False)
    np.testing.assert_allclose(res.phi_abs[0], phi_abs, atol=1e-15)
    np.testing.assert_allclose(res.dphi_abs[0], rate_abs, atol=1e-18)
    np.testing.assert_allclose(res.phi[0], np.diff(phi_abs, prepend=0.0), atol=1e-15)
    # from the file: relative 2.5 deg, so absolute 2.5, 5, ..., 12.5 deg
    res = simulate(table1, 0.05, progress=False)
    np.testing.assert_allclose(res.phi_abs_deg[0], [2.5, 5.0, 7.5, 10.0, 12.5])


def test_exported_model_file_has_the_initial_state_used(table1):
    # an explicit state replaces the file's [initial] (relative 2.5 deg) in spacecraft_toml
    w = table1.orbit.rate
    phi_abs = np.radians([1.0, 2.0, -1.0, 0.5, 3.0])
    rate_abs = np.array([0.01, -0.02, 0.0, 0.03, 0.0]) * w
    res = simulate(table1, 0.02,
                   initial=InitialState(tuple(phi_abs), tuple(rate_abs / w), absolute=True),
                   progress=False)
    stored = loads(res.to_xarray(hinge_loads=False).attrs["spacecraft_toml"])
    phi, rate = stored.initial.relative()
    np.testing.assert_allclose(phi, np.diff(phi_abs, prepend=0.0), rtol=1e-15, atol=1e-18)
    np.testing.assert_allclose(rate, np.diff(rate_abs, prepend=0.0) / w, rtol=1e-14)
    # and it reproduces the run
    again = simulate(stored, 0.02, progress=False)
    np.testing.assert_allclose(again.phi_abs, res.phi_abs, rtol=0, atol=1e-15)
    np.testing.assert_allclose(again.dphi_abs, res.dphi_abs, rtol=0, atol=1e-18)
    # only phi0 given: the rates are zero, as documented
    res = simulate(table1, 0.02,
                   initial=InitialState(tuple([0.01] * 5), (0.0,) * table1.n_bodies),
                   progress=False)
    assert res.spacecraft.initial.dphi_dtheta == (0.0,) * 5
    # nothing given: the file's own [initial] stays
    res = simulate(table1, 0.02, progress=False)
    stored = loads(res.to_xarray(hinge_loads=False).attrs["spacecraft_toml"])
    np.testing.assert_allclose(np.degrees(stored.initial.relative()[0]), [2.5] * 5)


def test_progress_bar_only_when_asked_or_on_a_terminal(table1, capsys):
    simulate(table1, 0.2, progress=None)  # pytest's stderr is not a terminal
    assert capsys.readouterr().err == ""
    simulate(table1, 0.2, progress=True)
    assert "orbits" in capsys.readouterr().err


def test_step_budget_exhausted_is_a_failure_with_partial(table1):
    with pytest.raises(SimulationError, match="more than 50 steps") as info:
        simulate(table1, 2, "exact", solver=Solver(max_steps=50), progress=False)
    assert info.value.partial.orbits[-1] > 0.0 and not info.value.partial.complete


@pytest.mark.parametrize("method", ["RK45", "Radau", "BDF", "LSODA"])
def test_other_solvers_agree(table1, exact10, method):
    res = simulate(table1, OutputTimes(0.5, 200), "exact",
                   solver=Solver(method=method, rtol=1e-9, atol=1e-11), progress=False)
    k = len(res.t)
    np.testing.assert_allclose(res.phi, exact10.phi[:k], rtol=0, atol=1e-6)

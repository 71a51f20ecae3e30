"""The three-dimensional linear model in time: against the exact model, the planar linear
model, its own closed form and its energy."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import chainsat
from chainsat import OutputTimes
from chainsat.dynamics.system import SpatialLinearDynamics

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def boom():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        return chainsat.load(EXAMPLES / "boom_gimbal.toml")


def _start(dyn: SpatialLinearDynamics, scale: float) -> np.ndarray:
    """A full state at ``scale`` times a fixed mix of minimal coordinates and speeds."""
    nv = dyn.lin.n
    rng = np.random.default_rng(11)
    z = np.concatenate([rng.uniform(-1, 1, nv), rng.uniform(-1, 1, nv) * dyn.spacecraft.orbit.rate])
    return dyn.spatial_states(scale * z)


def test_linear_model_is_the_exact_model_to_second_order_in_the_amplitude(boom):
    """The gap between the linear and the exact response is O(amplitude^2): halving the
    amplitude quarters it (a first-order error in the linearization would only halve it)."""
    dyn = SpatialLinearDynamics(boom)
    times = OutputTimes(0.5, 100)
    gaps = []
    for scale in (2e-3, 1e-3):
        y0 = _start(dyn, scale)
        exact = chainsat.simulate(boom, times, "exact", initial=y0)
        linear = chainsat.simulate(boom, times, "linear", initial=y0)
        assert linear.is_spatial and linear.model == "linear"
        gaps.append(np.max(np.abs(exact.euler_deg - linear.euler_deg)))
    assert 3.6 < gaps[0] / gaps[1] < 4.4


def test_modal_superposition_equals_integration_and_conserves_energy(boom):
    times = OutputTimes(2, 50)
    dyn = SpatialLinearDynamics(boom)
    y0 = _start(dyn, 1e-2)
    integrated = chainsat.simulate(boom, times, "linear", initial=y0)
    modal = chainsat.simulate(boom, times, "linear", initial=y0, linear_solution="modal")
    np.testing.assert_allclose(modal.y, integrated.y, rtol=0,
                               atol=1e-7 * np.max(np.abs(integrated.y)))
    # no dampers, no inputs: x' M x' / 2 + x K x / 2 is conserved (G does no work)
    assert integrated.jacobi_drift() < 1e-8
    h = modal.jacobi()
    assert np.max(np.abs(h - h[0])) <= 1e-9 * abs(h[0])


def test_planar_chain_in_three_dimensions_gives_the_planar_linear_model(table1):
    """Two linearizations written apart: the planar matrices of Eq. 57 and the complex-step
    three-dimensional one; on Table 1 their responses must agree, roll and yaw staying zero."""
    times = OutputTimes(1, 40)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        planar = chainsat.simulate(table1, times, "linear")
        spatial = chainsat.simulate(table1, times, "linear", spatial=True)
    np.testing.assert_allclose(spatial.euler_deg[..., 0], planar.phi_abs_deg, rtol=0,
                               atol=1e-6 * np.max(np.abs(planar.phi_abs_deg)))
    assert np.max(np.abs(spatial.euler_deg[..., 1:])) <= 1e-9


def test_linear_model_refuses_an_eccentric_orbit_and_callable_modal_inputs(boom):
    import dataclasses

    ecc = dataclasses.replace(boom, orbit=dataclasses.replace(boom.orbit, eccentricity=0.1))
    with pytest.raises(chainsat.ModelError, match="eccentricity"):
        chainsat.simulate(ecc, 0.1, "linear")
    with pytest.raises(chainsat.ModelError, match="constant torques"):
        chainsat.simulate(boom, 0.1, "linear", linear_solution="modal",
                          inputs=chainsat.Inputs(lambda t, y: np.zeros((3, 3))))


def test_linear_result_has_the_full_three_dimensional_view(boom, tmp_path):
    """States in minimal coordinates, views in the full layout: unit quaternions, a file and
    a report like any run."""
    pytest.importorskip("plotly")
    res = chainsat.simulate(boom, OutputTimes(0.2, 50), "linear")
    ds = res.to_xarray()
    np.testing.assert_allclose(np.linalg.norm(ds["quaternion"].values, axis=-1), 1.0,
                               atol=1e-12)
    assert "minimal coordinates" in ds["state"].attrs["long_name"]
    html = res.to_html(tmp_path / "linear.html")
    assert (tmp_path / "linear.html").stat().st_size > 0 and "boom_gimbal" in html

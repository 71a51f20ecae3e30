"""The compiled DOP853 loop on eccentric orbits (the true anomaly as one more state) against
SciPy stepping over the same right-hand side, and its circular limit."""

from __future__ import annotations

import numpy as np
import pytest

from chainsat.dynamics import articulated as ab
from chainsat.dynamics.spatial_model import SpatialModel
from chainsat.fast import integrator as fi
from chainsat.model import Body, Hinge, Orbit, Spacecraft
from chainsat.simulation.spatial import OutputTimes, Solver, orbit_args, simulate_spatial


def ball_chain(e: float, nu0: float = 0.0) -> Spacecraft:
    """Two bodies, a ball joint and a revolute hinge off the body axes, tumbling a little."""
    bodies = (Body("B0", 100.0, (40.0, 60.0, 70.0), l=(1.0, 0.2, 0.0)),
              Body("B1", 20.0, (5.0, 8.0, 9.0), c=(0.8, 0.0, 0.1), l=(1.6, 0.0, 0.0)),
              Body("B2", 10.0, (2.0, 3.0, 4.0), c=(0.5, 0.1, 0.0)))
    hinges = (Hinge(kind="spherical", stiffness=0.3),
              Hinge(axes=((0.0, 0.6, 0.8),), stiffness=0.1))
    return Spacecraft(bodies, hinges, Orbit("altitude_km", 600.0, eccentricity=e,
                                            true_anomaly=nu0))


def tumbling(sc: Spacecraft, seed: int = 1) -> np.ndarray:
    """A state a few degrees and a few tenths of the orbital rate off the vertical rest."""
    lay = SpatialModel.from_spacecraft(sc).layout
    rng = np.random.default_rng(seed)
    y = lay.from_planar(np.zeros(lay.n), np.zeros(lay.n))
    y[:lay.nq] += rng.normal(size=lay.nq) * 0.05
    y[lay.nq:] += rng.normal(size=lay.nv) * 0.3 * sc.orbit.rate
    return lay.normalize(y)


@pytest.mark.parametrize("field", ["gravity-gradient", "inverse-square"])
def test_compiled_eccentric_run_equals_scipy_stepping(field):
    sc = ball_chain(0.2, nu0=1.0)
    kw = {"field": field, "y0": tumbling(sc), "body_torque": np.full((3, 3), 1e-5),
          "hinge_torque": [1e-5] * 4}
    fast = simulate_spatial(sc, OutputTimes(1.5, 30), Solver(rtol=1e-12, atol=1e-14), **kw)
    slow = simulate_spatial(sc, OutputTimes(1.5, 30),
                            Solver(rtol=1e-12, atol=1e-14, backend="scipy"), **kw)
    assert fast.settings["backend"] == "compiled"
    assert slow.settings["backend"] == "scipy+numba-rhs"
    assert fast.complete and slow.complete
    np.testing.assert_allclose(fast.y, slow.y, rtol=0, atol=1e-9)


def test_kepler_right_hand_side_at_zero_eccentricity_is_the_circular_one():
    sc = ball_chain(0.0)
    model = SpatialModel.from_spacecraft(sc)
    size = model.layout.size
    rng = np.random.default_rng(3)
    y = model.layout.normalize(rng.normal(size=size) * 0.3 + np.r_[1.0, np.zeros(size - 1)])
    bt, ht = rng.normal(size=(3, 3)) * 1e-4, rng.normal(size=4) * 1e-4
    data = model.create_data(float)
    circ = np.empty(size)
    ab.rhs(model.ints, model.props, model.omega, y, bt, ht, data.ws, data.IA, data.tmp, circ)
    ecc = np.empty(size + 1)
    ab.rhs_orbit_args(orbit_args(model, sc.orbit, 0.0, bt, ht, model.create_data(float)),
                      np.append(y, 2.7), ecc)
    assert np.array_equal(ecc[:size], circ)  # (n, 0, n^2) exactly: the same arithmetic
    assert ecc[size] == model.omega


def test_copies_in_one_state_move_as_each_alone():
    # a batch of perturbed flows shares the frame state and the steps, nothing else
    sc = ball_chain(0.3, nu0=-0.5)
    model = SpatialModel.from_spacecraft(sc)
    res = simulate_spatial(sc, OutputTimes(t=(0.0, sc.orbit.period)),
                           Solver(rtol=1e-12, atol=1e-14), y0=tumbling(sc))
    y0 = res.y[0]
    other = model.layout.normalize(y0 + 1e-3)
    args = orbit_args(model, sc.orbit, 0.0, np.zeros((3, 3)), np.zeros(4),
                      model.create_data(float))
    size = model.layout.size
    atol = np.full(2 * size + 1, 1e-14)
    out = fi.run(ab.rhs_orbit_args, args, np.concatenate([y0, other, [sc.orbit.true_anomaly]]),
                 np.array([0.0, sc.orbit.period]), 1e-12, atol)
    assert out.status == fi.OK
    np.testing.assert_allclose(out.y[-1, :size], res.y[-1], atol=1e-9)
    # one orbit of the true anomaly is 2 pi
    assert out.y[-1, -1] - out.y[0, -1] == pytest.approx(2 * np.pi, abs=1e-11)

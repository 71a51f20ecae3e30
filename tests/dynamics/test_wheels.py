"""Reaction wheels as states of the three-dimensional dynamics: conservation laws, the
gyrostat's roll-yaw frequencies (derived here with SymPy) and the speed limit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from chainsat.dynamics import spatial_linear as sl
from chainsat.dynamics.coordinates import initial_state
from chainsat.dynamics.spatial_model import (
    SpatialModel,
    angular_momentum,
    jacobi_integral,
)
from chainsat.model import RPM, Body, Hinge, Orbit, Spacecraft, Wheel
from chainsat.simulation.options import OutputTimes, Solver
from chainsat.simulation.spatial import simulate_spatial

INERTIA = ((10.0, 0.3, 0.0), (0.3, 12.0, 0.0), (0.0, 0.0, 14.0))


def _hub_with_wheels(rate: float, **wheel) -> Spacecraft:
    wheels = (Wheel("hub", (1.0, 0.0, 0.0), 0.05, **wheel),
              Wheel("hub", (0.0, 0.6, 0.8), 0.04, **wheel),
              Wheel("arm", (0.0, 0.0, 1.0), 0.03, **wheel))
    bodies = (Body("hub", 100.0, INERTIA, l=(1.0, 0.0, 0.0)),
              Body("arm", 10.0, ((1.0, 0, 0), (0, 2.0, 0), (0, 0, 2.5)), c=(0.5, 0.1, 0.0)))
    return Spacecraft(bodies, (Hinge(kind="universal", axes=((0, 0, 1.0), (0, 1.0, 0))),),
                      Orbit.from_rate(rate), wheels=wheels)


def _tumbling(sc: Spacecraft) -> tuple[SpatialModel, np.ndarray]:
    model = SpatialModel.from_spacecraft(sc)
    y = initial_state(sc, model.layout)
    lay = model.layout
    y[lay.nq:lay.nq + 3] = [0.02, -0.01, 0.015]
    y[lay.nq + 3:lay.nq + 5] = [0.01, -0.02]
    y[lay.wheel_start:] = [50.0, -30.0, 20.0]
    return model, y


def _inertial(h_ft: np.ndarray, rate: float, t: np.ndarray) -> np.ndarray:
    c, s = np.cos(rate * t), np.sin(rate * t)
    return np.stack([c * h_ft[:, 0] - s * h_ft[:, 1], s * h_ft[:, 0] + c * h_ft[:, 1],
                     h_ft[:, 2]], axis=1)


def test_spin_up_conserves_inertial_angular_momentum():
    """Motor torques are internal: in a free-floating chain (orbital rate 1e-9 rad/s, the
    gravity gradient ~1e-18 of the dynamics) the total angular momentum stays fixed in inertial
    space while three wheels spin up, one of them on the hinged arm."""
    rate = 1e-9
    sc = _hub_with_wheels(rate)
    model, y0 = _tumbling(sc)
    torque = np.array([0.0, 0.0, 0.02, -0.03, 0.01])  # two hinge dofs, then three wheels
    res = simulate_spatial(sc, OutputTimes(t=tuple(np.linspace(0.0, 60.0, 7))),
                           Solver(rtol=1e-11, atol=1e-13), y0=y0, hinge_torque=torque)
    y = np.asarray(res.y)
    h = _inertial(np.array([angular_momentum(model, yy) for yy in y]), rate, np.asarray(res.t))
    lay = model.layout
    spun = y[-1, lay.wheel_start:] - y0[lay.wheel_start:]
    assert np.all(np.abs(spun) > 5.0)  # the wheels did spin up
    assert np.max(np.abs(h - h[0])) < 1e-9 * np.linalg.norm(h[0]) + 1e-12


def test_free_wheels_conserve_the_jacobi_integral_in_orbit():
    """No friction, no motor torque: the Jacobi integral (kinetic energy relative to the
    orbiting frame, less the frame's, plus the gravity-gradient potential of the bodies and of
    the wheels' axial inertia) is constant on a circular orbit."""
    rate = 1e-3
    sc = _hub_with_wheels(rate)
    model, y0 = _tumbling(sc)
    res = simulate_spatial(sc, OutputTimes(t=tuple(np.linspace(0.0, 3000.0, 5))),
                           Solver(rtol=1e-11, atol=1e-13), y0=y0)
    h = np.array([jacobi_integral(model, yy) for yy in np.asarray(res.y)])
    assert np.max(np.abs(h - h[0])) < 1e-8 * abs(h[0])


def test_driven_wheel_holds_its_largest_speed():
    """A constant motor torque past the limit: the wheel accelerates at the clipped torque up to
    its largest speed, then stays there: never above, and within the 0.1 % band where the
    motor torque fades out."""
    wmax = 600.0 * RPM
    wheel = Wheel("hub", (0.0, 0.0, 1.0), 0.05, max_torque=0.2, max_speed=wmax)
    sc = Spacecraft((Body("hub", 100.0, INERTIA),), (), Orbit.from_rate(1e-9),
                    wheels=(wheel,))
    lay = SpatialModel.from_spacecraft(sc).layout
    # 0.5 N m asked, 0.2 N m available: 62.8 rad/s reached in ~16 s; run 40 s
    res = simulate_spatial(sc, OutputTimes(t=tuple(np.linspace(0.0, 40.0, 41))),
                           hinge_torque=np.array([0.5]))
    w = np.asarray(res.y)[:, lay.wheel_start]
    # about the decoupled z axis: J (dw_z/dt + dW/dt) = tau and I33 dw_z/dt = -tau, so the
    # relative speed grows at tau (1/J + 1/I33) with tau clipped to 0.2 N m
    assert w[5] == pytest.approx(5.0 * 0.2 * (1.0 / 0.05 + 1.0 / 14.0), rel=1e-9)
    assert np.all(w <= wmax * (1.0 + 1e-9))
    assert np.all(w[25:] >= wmax * (1.0 - 1e-3))


def _gyrostat_polynomial_roots(inertia, J, n, wheel_speed):
    """Roots of the characteristic polynomial of a rigid gyrostat in a circular orbit, a free
    wheel along b3 (the orbit normal at rest), derived here from Euler's equations:
    ``I w' + w x (I w + h_a b3) = 3 n^2 c1 x (I_t c1)`` with ``h_a = J (b3 . w + W)`` constant
    (no motor torque), w the inertial rate, c1 the local vertical in body axes and
    ``I_t = I + J b3 b3^T`` (the wheel's axial inertia feels the gradient too); attitude
    theta small, ``C = 1 + [theta x]`` (body -> F_t), ``w = C^T n t3 + theta'``."""
    import sympy as sp

    s = sp.symbols("s")
    th = sp.Matrix(sp.symbols("th1:4"))
    I = sp.Matrix(inertia)
    b3 = sp.Matrix([0, 0, 1])
    t1, t3 = sp.Matrix([1, 0, 0]), sp.Matrix([0, 0, 1])

    def skew(v):
        return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])

    # Laplace form about rest: theta = X e^{st}, every term to first order in X
    X = sp.Matrix(sp.symbols("X1:4"))
    CT = sp.eye(3) - skew(X)
    w = CT * t3 * n + s * X               # w, and w' = d/dt of it
    wd = -skew(s * X) * t3 * n + s**2 * X
    h_a = J * (n + wheel_speed)
    It = I + J * b3 * b3.T
    c1 = CT * t1
    lhs = I * wd + w.cross(I * w + h_a * b3)
    rhs = 3 * n**2 * c1.cross(It * c1)
    eqs = [sp.expand(e) for e in (lhs - rhs)]
    # keep the first-order part (the zero-order part vanishes at the equilibrium)
    lin = sp.Matrix([[sp.diff(e, x).subs({xx: 0 for xx in X}) for x in X] for e in eqs])
    assert all(sp.simplify(e.subs({xx: 0 for xx in X})) == 0 for e in eqs)
    poly = sp.Poly(sp.expand(lin.det()), s)
    del th
    return np.roots([complex(c) for c in poly.all_coeffs()])


def test_momentum_bias_wheel_gives_the_gyrostat_roll_yaw_frequencies():
    """A pitch wheel of 50 N m s on one rigid body: the linear model about the steady spin
    has the eigenvalues of the gyrostat's characteristic polynomial (Hughes, Spacecraft
    Attitude Dynamics, ch. 9, derived above), plus one zero (the wheel's axial momentum)."""
    n, J, speed = 1.1e-3, 0.1, 500.0
    inertia = ((300.0, 0.0, 0.0), (0.0, 400.0, 0.0), (0.0, 0.0, 350.0))
    sc = Spacecraft((Body("hub", 500.0, inertia),), (), Orbit.from_rate(n),
                    wheels=(Wheel("hub", (0.0, 0.0, 1.0), J, speed=speed),))
    model = SpatialModel.from_spacecraft(sc)
    y0 = initial_state(sc, model.layout)
    y0[model.layout.wheel_start] = speed
    y_eq, res = sl.equilibrium(model, y0)
    assert res < 1e-12 * n**2 and y_eq[model.layout.wheel_start] == speed
    eig = np.linalg.eigvals(sl.state_matrix(model, y_eq))
    expected = np.append(_gyrostat_polynomial_roots(inertia, J, n, speed), 0.0)
    scale = np.abs(expected).max()
    for lam in expected:
        assert np.min(np.abs(eig - lam)) < 1e-7 * scale
    # the momentum bias stiffens roll-yaw: the slow (orbital) and nutation pairs
    freqs = np.sort(np.abs(eig.imag[eig.imag > 0]))
    assert freqs[-1] == pytest.approx(J * (n + speed) / math.sqrt(300.0 * 400.0), rel=0.01)

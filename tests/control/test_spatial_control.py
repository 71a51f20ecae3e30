"""Three-dimensional state space, controllability in words and the LQR hold on the exact
model, against closed forms and the linear closed loop."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import chainsat
from chainsat.control import controllability, hold, lqr
from chainsat.dynamics.spatial_model import SpatialModel
from chainsat.model import Body, Orbit, Spacecraft, SpatialInitialState
from chainsat.rotations import euler321_to_quat

pytest.importorskip("control")

INERTIA = (60.0, 70.0, 120.0)


def one_body(initial=None) -> Spacecraft:
    return Spacecraft((Body("B0", 100.0, INERTIA),), (), Orbit("altitude_km", 500.0), initial)


def test_state_space_names_and_decoupled_controllability():
    lin = chainsat.linearize(one_body(), spatial=True)
    sys = lin.to_statespace()
    assert sys.input_labels == ["G_E[B0]_x", "G_E[B0]_y", "G_E[B0]_z"]
    assert sys.state_labels[:3] == ["rot[B0]_x", "rot[B0]_y", "rot[B0]_z"]
    labels = sys.state_labels + sys.output_labels
    assert len(set(labels)) == len(labels) and not any("theta" in s for s in labels)
    # a torque about the orbit normal moves pitch only: the roll-yaw pair is uncontrollable,
    # and the uncontrollable eigenvalues are the roll-yaw quartic's roots
    c = controllability(lin, ["G_E[B0].z"])
    assert c.rank == 2 and not c.controllable and "NOT controllable" in str(c)
    k_r = (INERTIA[2] - INERTIA[0]) / INERTIA[1]
    k_y = (INERTIA[2] - INERTIA[1]) / INERTIA[0]
    b, cc = 1 + 3 * k_r + k_r * k_y, 4 * k_r * k_y
    s2 = np.roots([1, b, cc])  # s^2 in units of Omega^2
    expected = np.sort(np.sqrt(-s2.real)) * lin.omega
    got = np.sort(np.abs(c.uncontrollable.imag))[::2]
    np.testing.assert_allclose(got, expected, rtol=1e-9)
    # a torque about t1 or t2 moves roll-yaw only
    assert controllability(lin, ["G_E[B0].x"]).rank == 4
    assert controllability(lin, "B0").controllable


def test_hold_flies_the_linear_closed_loop_at_small_amplitude():
    amp = np.radians(0.05)
    q0 = euler321_to_quat(amp, -amp, 0.5 * amp)
    sc = one_body(SpatialInitialState((tuple(q0),), ((0.0, 0.0, 0.0),)))
    lin = chainsat.linearize(sc, spatial=True, warn=False)
    design = lqr(lin, "B0", max_angle=np.radians(0.5), max_torque=1e-3)
    res = hold(sc, design, orbits=0.3, samples_per_orbit=60)
    # the linear closed loop from the same minimal coordinates
    from chainsat.floquet import to_minimal

    model = SpatialModel.from_spacecraft(sc)
    x0 = to_minimal(model, lin.state_eq, res.sim.y[0])
    A, B = lin.state_matrices()
    Acl = A - B[:, design.actuators] @ design.K
    x_lin = np.array([sla.expm(Acl * t) @ x0 for t in res.t])
    x_nl = np.array([to_minimal(model, lin.state_eq, y) for y in res.sim.y])
    scale = np.abs(x0).max()
    assert np.max(np.abs(x_nl[:, :3] - x_lin[:, :3])) < 2e-3 * scale  # second order in amp
    assert res.pointing_error_deg[-1, 0] < 0.2 * res.pointing_error_deg[0, 0]


def test_hold_respects_saturation():
    amp = np.radians(2.0)
    sc = one_body(SpatialInitialState((tuple(euler321_to_quat(amp, amp, -amp)),),
                                      ((0.0, 0.0, 0.0),)))
    lin = chainsat.linearize(sc, spatial=True, warn=False)
    design = lqr(lin, "B0", max_angle=np.radians(0.1), max_torque=1e-3)
    res = hold(sc, design, orbits=0.1, saturation=2e-4, samples_per_orbit=100)
    assert np.max(np.abs(res.u)) <= 2e-4 * (1 + 1e-12)
    assert "saturated: " in res.summary()
    # the histories as a Dataset: torque and power per actuator, power = torque x driven rate
    ds = res.to_xarray()
    assert ds["torque"].attrs["units"] == "N m" and ds.sizes["actuator"] == res.u.shape[1]
    np.testing.assert_array_equal(ds["power"].values, res.u * res.rates)
    np.testing.assert_allclose(np.linalg.norm(ds["quaternion"].values, axis=-1), 1.0,
                               atol=1e-9)
    df = res.to_pandas()
    assert len(df) == len(res.t) and df.columns.is_unique
    m = res.u.shape[1]
    assert sum(c.startswith(("torque[", "power[")) for c in df.columns) == 2 * m  # no cross
    assert "<table" in res._repr_html_() and len(repr(res)) < 250


def test_sparse_samples_of_a_fast_loop_are_flagged():
    from chainsat.control.results import resolution_note

    t = np.linspace(0.0, 100.0, 11)  # 10 s apart
    assert resolution_note(t, np.array([-0.05 + 0.05j])) is None  # time constant 14 s
    note = resolution_note(t, np.array([-0.05, -2.0]))  # time constant 0.5 s
    assert note is not None and "10 s apart" in note and "0.5 s" in note

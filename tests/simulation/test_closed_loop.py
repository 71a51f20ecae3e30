"""Attitude PD on reaction wheels, flown at a sample rate on the exact model: the slew of a
rigid body is the second-order loop's (closed form), and the wheels absorb the momentum."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from chainsat import cli
from chainsat.dynamics.spatial_model import SpatialModel, angular_momentum
from chainsat.io.model_file import save
from chainsat.model import Body, Controller, Orbit, Spacecraft, SpatialInitialState, Wheel
from chainsat.simulation.options import OutputTimes
from chainsat.simulation.spatial import simulate_spatial

INERTIA = ((300.0, 0.0, 0.0), (0.0, 400.0, 0.0), (0.0, 0.0, 500.0))
WN, ZETA, SLEW = 0.05, 0.5, math.radians(2.0)


def _slew(sample: float) -> Spacecraft:
    wheels = tuple(Wheel("hub", a, 0.05, max_torque=1.0)
                   for a in ((1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0)))
    J = np.diag(INERTIA)
    ctl = Controller("attitude_pd", "hub", (math.cos(SLEW / 2), 0.0, 0.0, math.sin(SLEW / 2)),
                     tuple(2 * WN**2 * J), tuple(2 * ZETA * WN * J), sample=sample)
    # a free-floating body (orbital rate 1e-9 rad/s: no gravity gradient to speak of)
    return Spacecraft((Body("hub", 500.0, INERTIA),), (), Orbit.from_rate(1e-9),
                      wheels=wheels, controllers=(ctl,))


def _step(t: np.ndarray) -> np.ndarray:
    """Unit step response of w_n^2 / (s^2 + 2 zeta w_n s + w_n^2)."""
    wd = WN * math.sqrt(1 - ZETA**2)
    return 1 - np.exp(-ZETA * WN * t) * (np.cos(wd * t)
                                         + ZETA / math.sqrt(1 - ZETA**2) * np.sin(wd * t))


def _settling(t: np.ndarray, x: np.ndarray, band: float = 0.02) -> float:
    outside = np.nonzero(np.abs(x - 1.0) > band)[0]
    return float(t[outside[-1] + 1])


def test_pd_slew_matches_the_second_order_loop():
    """A 2 deg pitch slew (small angle: dq_v = theta / 2, so Kp = 2 w_n^2 J, Kd = 2 zeta w_n J
    give w_n and zeta per axis): overshoot exp(-pi zeta / sqrt(1 - zeta^2)), peak time and the
    2 % settling time of the closed form, at a sample period 500 times shorter than
    1 / w_n."""
    t = np.linspace(0.0, 200.0, 4001)
    res = simulate_spatial(_slew(0.04), OutputTimes(t=tuple(t)))
    assert res.status == "complete"
    pitch = res.euler_deg[:, 0, 0] / math.degrees(SLEW)
    overshoot = math.exp(-math.pi * ZETA / math.sqrt(1 - ZETA**2))
    assert pitch.max() - 1.0 == pytest.approx(overshoot, rel=5e-3)
    assert t[np.argmax(pitch)] == pytest.approx(math.pi / (WN * math.sqrt(1 - ZETA**2)),
                                                rel=5e-3)
    assert _settling(t, pitch) == pytest.approx(_settling(t, _step(t)), rel=1e-2)
    assert np.max(np.abs(res.euler_deg[:, 0, 1:])) < 1e-6  # roll and yaw stay put
    # the wheels took the momentum: the total stays put (internal torques only; the orbit's
    # 1e-9 rad/s turns it by 2e-7 rad over the run)
    model = SpatialModel.from_spacecraft(res.spacecraft)
    h = np.array([angular_momentum(model, y) for y in res.y[::400]])
    assert np.max(np.abs(h - h[0])) < 1e-12
    assert np.max(np.abs(res.wheel_momentum[:, 2])) > 1e-3


def test_zero_order_hold_between_samples():
    """The commands are held: the recorded wheel torque is piecewise constant on the samples
    (here 2 s, with outputs every 0.5 s)."""
    t = np.arange(0.0, 20.0 + 0.25, 0.5)
    res = simulate_spatial(_slew(2.0), OutputTimes(t=tuple(t)))
    tau = res.wheel_torque[:, 2]
    # outputs at 0.5, 1.0, 1.5, 2.0 s lie in the first interval: one command
    assert tau[1] == tau[2] == tau[3] == tau[4] == tau[0]
    assert tau[5] != tau[4]
    # open loop ignores the controller: nothing moves
    still = simulate_spatial(_slew(2.0), OutputTimes(t=tuple(t)), open_loop=True)
    assert np.max(np.abs(still.euler_deg)) == 0.0


def test_cli_closes_the_loop_and_writes_the_wheels(tmp_path, capsys):
    """``chainsat simulate`` flies the file's controller (a 2 deg pitch offset corrected
    within a fraction of an orbit, the pointing error reported), ``--open-loop`` ignores it,
    and the NetCDF file carries the wheel histories."""
    import xarray as xr

    q = (math.cos(SLEW / 2), 0.0, 0.0, -math.sin(SLEW / 2))  # 4 deg from the target
    sc = replace(_slew(1.0).with_orbit(Orbit.from_rate(1e-3)),
                 initial=SpatialInitialState((q,), ((0.0, 0.0, 0.0),)))
    path = tmp_path / "pd.toml"
    save(sc, path)
    out = tmp_path / "run.nc"
    assert cli.main(["simulate", str(path), "--orbits", "0.2", "--out", str(out),
                     "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "pointing error" in text and "closed loop" in text
    with xr.open_dataset(out) as ds:
        assert ds["wheel_speed_rpm"].dims == ("time", "wheel")
        assert ds["wheel_torque"].attrs["units"] == "N m"
        assert float(ds["pointing_error_deg"][-1]) < 0.05 * 4.0  # from 4 deg
    assert cli.main(["simulate", str(path), "--orbits", "0.2", "--open-loop",
                     "--no-progress"]) == 0
    assert "pointing error" not in capsys.readouterr().out


def test_python_controller_flies_like_the_compiled_law():
    """The same quaternion-feedback law written in NumPy as a ``python`` controller (called
    once per sample) gives the compiled law's run."""
    sc = _slew(0.5)
    ctl = sc.controllers[0]
    qt, kp, kd = np.array(ctl.target_quaternion), np.array(ctl.kp), np.array(ctl.kd)

    def law(t, sensed):
        q = sensed["quaternion"]
        w = qt[0] * q[0] + qt[1:] @ q[1:]
        v = qt[0] * q[1:] - q[0] * qt[1:] - np.cross(qt[1:], q[1:])  # vector part of qt* q
        u = -kp * np.sign(w) * v - kd * sensed["omega"]
        return -u  # wheel axes along the body axes: tau = -u

    py = replace(sc, controllers=(Controller("python", "hub", actuators=("wheel:*",),
                                             sample=0.5, function=law),))
    t = tuple(np.linspace(0.0, 60.0, 13))
    a = simulate_spatial(sc, OutputTimes(t=t))
    b = simulate_spatial(py, OutputTimes(t=t))
    assert np.max(np.abs(a.y - b.y)) < 1e-12

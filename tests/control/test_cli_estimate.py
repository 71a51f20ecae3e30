"""Estimate mode against closed forms; the maneuver and estimate commands end to end."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

import chainsat
from chainsat.cli import main
from chainsat.control.estimate import estimate
from chainsat.dynamics.paper import two_body_corrected
from tests.control.helpers import TWO_BODY


@pytest.fixture(scope="module")
def two_body():
    return chainsat.load(TWO_BODY)


def test_sec7_statics_match_eq58(two_body):
    """Holding phi1 off the vertical at rest: [G_E^0, G_H^01] = 3 Omega^2 K phi (Eq. 58 with
    the corrected Eq. 59 stiffness); an external torque on B0 is cancelled by G_E^0 alone."""
    b0, b1 = two_body.bodies
    _, K = two_body_corrected(b0.mass, b1.mass, b0.l[0], b1.c[0],
                              tuple(np.diag(b0.inertia)), tuple(np.diag(b1.inertia)))
    th = math.radians(0.5)
    want = 3 * two_body.orbit.rate**2 * K @ np.array([0.0, th])
    est = estimate(two_body, hold_attitude={"phi1": th}, duration=600.0, lqr_hold=False)
    (_, df), = est.cases
    lin = df.xs("linear closed form", level="method")["peak_torque_N_m"].to_numpy()
    np.testing.assert_allclose(lin, np.abs(want), rtol=1e-9)
    ex = df.xs("exact static", level="method")["peak_torque_N_m"].to_numpy()
    np.testing.assert_allclose(ex, np.abs(want), rtol=1e-4)  # sin(th) ~ th
    est = estimate(two_body, hold_torque=[2e-3, 0.0], duration=600.0, lqr_hold=False)
    (_, df), = est.cases
    np.testing.assert_allclose(df["peak_torque_N_m"].to_numpy(), [2e-3, 2e-3, 0, 0],
                               atol=1e-15)
    np.testing.assert_allclose(df["torque2_N2_m2_s"].iloc[0], 4e-6 * 600.0)


def test_small_slew_estimate_linear_and_exact_agree(two_body):
    est = estimate(two_body, slew={"phi0": math.radians(1.0)}, duration=600.0, intervals=30)
    (_, df), = est.cases
    a = df.xs("linear closed form", level="method")
    b = df.xs("exact optimizer", level="method")
    np.testing.assert_allclose(a["peak_torque_N_m"], b["peak_torque_N_m"], rtol=5e-3)
    np.testing.assert_allclose(a["torque2_N2_m2_s"], b["torque2_N2_m2_s"], rtol=5e-3)
    assert est.to_pandas().index.names == ["case", "actuator", "method"]


def test_maneuver_command_writes_histories_and_figure(tmp_path, capsys):
    out, fig = tmp_path / "m.nc", tmp_path / "m.png"
    rc = main(["maneuver", str(TWO_BODY), "--to", "phi0=20deg,phi1=-30deg", "--duration",
               "0.25orbit", "--intervals", "40", "--out", str(out), "--plot", str(fig)])
    text = capsys.readouterr().out
    assert rc == 0 and "within the tolerance" in text and "Solve_Succeeded" in text
    ds = xr.open_dataset(out)
    assert math.degrees(float(ds["phi"].isel(time=-1, body=1))) == pytest.approx(-30.0, abs=1e-9)
    assert fig.stat().st_size > 10_000
    csv = tmp_path / "m.csv"
    assert main(["maneuver", str(TWO_BODY), "--to", "phi1=5deg", "--duration", "600s",
                 "--intervals", "20", "--no-replay", "--out", str(csv)]) == 0
    import pandas as pd

    table = pd.read_csv(csv, comment="#")
    assert list(table.columns[:3]) == ["time_s", "phi[B0]", "phi[B1]"]
    assert math.degrees(table["phi[B1]"].iloc[-1]) == pytest.approx(5.0, abs=1e-9)
    assert f"# phi_target[B1] = {math.radians(5.0):.17g} rad" in csv.read_text()


def test_commands_reject_bad_input_without_files(tmp_path, capsys):
    out = tmp_path / "x.nc"
    base = ["maneuver", str(TWO_BODY), "--duration", "0.25orbit", "--out", str(out)]
    assert main([*base, "--to", "phi0=20"]) == 2
    assert main([*base, "--to", "phi1=-30deg", "--hinge-limit", "20deg"]) == 2
    assert main([*base, "--to", "phi5=3deg"]) == 2
    assert main(["estimate", str(TWO_BODY), "--duration", "1orbit"]) == 2
    err = capsys.readouterr().err
    assert "phi0" in err and "hinge limit" in err and "Traceback" not in err
    assert not out.exists()


def test_infeasible_maneuver_exits_3_and_keeps_best_iterate(tmp_path, capsys):
    out = tmp_path / "x.nc"
    rc = main(["maneuver", str(TWO_BODY), "--to", "phi0=20deg", "--duration", "0.01orbit",
               "--torque-limit", "0.001", "--intervals", "20", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 3 and "IPOPT status" in err and "best iterate" in err
    assert not out.exists() and (tmp_path / "x.best-iterate.nc").exists()


@pytest.mark.parametrize("target", ["phi0=5deg", "B0.roll=5deg"])
def test_maneuver_on_an_eccentric_orbit_says_it_needs_a_circular_one(capsys, target):
    from chainsat.examples import path as example_path

    status = main(["maneuver", str(example_path("eccentric_resonance")), "--to", target,
                   "--duration", "0.1orbit"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1
    assert "orbit.eccentricity" in err[0] and "circular orbit" in err[0]


def test_a_replay_outside_the_tolerance_exits_4_with_a_hint(capsys):
    # eight intervals cannot resolve the light gimbal's swing: the replay misses by degrees
    from chainsat.examples import path as example_path

    status = main(["maneuver", str(example_path("hub_gimbal")), "--to",
                   "hub.roll_deg=15,instrument.q2=10deg", "--duration", "0.1orbit",
                   "--intervals", "8"])
    captured = capsys.readouterr()
    assert status == 4
    assert "OUTSIDE the tolerance" in captured.out
    hint = [ln for ln in captured.err.splitlines() if ln.startswith("chainsat:")]
    assert len(hint) == 1 and "--intervals" in hint[0] and "--hinge-limit" in hint[0]


def test_a_bad_three_dimensional_target_is_reported_as_typed(capsys):
    from chainsat.examples import path as example_path

    status = main(["maneuver", str(example_path("hub_gimbal")), "--to", "hub.rol=30deg",
                   "--duration", "0.1orbit"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1
    assert "--to.hub.rol = '30deg'" in err[0] and "roll" in err[0]


def test_the_lqr_rows_resolve_the_closed_loop(two_body):
    """The exact-LQR figures are sums over the hold's output samples: sampled by the closed
    loop's fastest pole they agree with the same loop sampled four times finer; at the hold's
    default 400 per orbit (a 0.1-orbit hold: 41 samples) they would not."""
    from chainsat.control import hold, lqr
    from chainsat.control.estimate import hold_samples
    from chainsat.control.lqr import static_hold_torque

    period = two_body.orbit.period
    T, dist = 0.1 * period, np.array([0.1, 0.0])  # a stiff loop: tau about 1 s
    est = estimate(two_body, hold_torque=dist, duration=T)
    rows = est.cases[-1][1].xs("exact LQR", level="method")
    lin = chainsat.linearize(two_body)
    u_ex = static_hold_torque(two_body, [0, 2], lin.phi_eq, dist)
    design = lqr(lin, [0, 2], max_torque=max(float(np.abs(u_ex).max()), 1e-6) * 2.0)
    tau = 1.0 / np.max(np.abs(design.poles))
    assert T / 40 > 5 * tau  # the default sampling is far too coarse for this loop

    def table(per_orbit):
        return hold(two_body, design, orbits=T / period, phi0=lin.phi_eq,
                    dphi0_rad_s=np.zeros(2), phi_ref=lin.phi_eq, disturbance=dist,
                    samples_per_orbit=per_orbit).actuators()

    fine = table(4 * hold_samples(design, period, T))
    cols = ["peak_torque_N_m", "rms_torque_N_m", "peak_power_W", "energy_abs_J",
            "torque2_N2_m2_s"]
    np.testing.assert_allclose(rows[cols].values, fine[cols].values, rtol=5e-3, atol=1e-15)
    coarse = table(400)
    assert np.max(np.abs(coarse[cols].values / fine[cols].values - 1.0)) > 0.02
    assert not any("not resolved" in note for note in est.notes)

"""The planar and three-dimensional maneuver results as one kind of object and file.

Both are :class:`ManeuverResult` s and write their shared quantities under the same names and
units, in the conventions of the simulation files (dimension ``time`` in s, ``orbits``,
``degree``). The energy balance a file reports is checked against the replayed trajectory's
own Jacobi integral (the simulation result's), and the work-energy theorem: the actuators'
work equals the change of the Jacobi integral (no dampers in these models).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import chainsat
from chainsat import rotations as rt
from tests.control.helpers import ROOT, TWO_BODY

pytest.importorskip("casadi")
from chainsat.control import ManeuverResult, SpatialManeuverResult, maneuver

HUB_GIMBAL = ROOT / "examples" / "hub_gimbal.toml"
ROLL, YAW, NOD = math.radians(10.0), math.radians(-5.0), math.radians(10.0)

# what both kinds record, with the unit each must carry (CF / UDUNITS spellings)
SHARED = {"torque": "N m", "power": "W", "torque_limit": "N m", "hinge_limit": "rad",
          "hinge_excursion": "rad", "torque_weight": "1", "replay_attitude_error": "rad",
          "replay_hinge_error": "rad", "replay_rate_drift": "rad",
          "replay_actuator_work": "J", "replay_jacobi_change": "J"}


@pytest.fixture(scope="module")
def planar():
    sc = chainsat.load(TWO_BODY)
    res = maneuver(sc, [math.radians(20.0), math.radians(-30.0)], 0.25 * sc.orbit.period,
                   intervals=20)
    return res, res.replay()


@pytest.fixture(scope="module")
def spatial():
    sc = chainsat.load(HUB_GIMBAL)
    res = maneuver(sc, {"hub.roll": ROLL, "hub.yaw": YAW, "instrument.q2": NOD},
                   0.1 * sc.orbit.period, intervals=8, hinge_limits=math.radians(30.0))
    return res, res.replay()


def test_both_kinds_are_maneuver_results_with_one_file_layout(planar, spatial):
    (p, p_rep), (s, s_rep) = planar, spatial
    assert isinstance(p, ManeuverResult) and isinstance(s, ManeuverResult)
    assert isinstance(s, SpatialManeuverResult) and not isinstance(p, SpatialManeuverResult)
    dp, ds = p.to_xarray(replay=p_rep), s.to_xarray(replay=s_rep)
    for name, units in SHARED.items():
        assert dp[name].attrs["units"] == units == ds[name].attrs["units"], name
    for name in ("torque", "power"):
        assert dp[name].dims == ds[name].dims == ("time", "actuator")
    # the time axis of the simulation files: ``time`` in s with ``orbits`` = t / period
    sim = chainsat.simulate(p.spacecraft, 0.01).to_xarray()
    for d, res in ((dp, p), (ds, s)):
        assert "t" not in d.dims and d["time"].attrs["units"] == sim["time"].attrs["units"]
        assert d["orbits"].dims == ("time",)
        np.testing.assert_allclose(d["orbits"], d["time"] / res.spacecraft.orbit.period)
        assert d["time"].values[-1] == pytest.approx(res.duration)
        for name, var in d.variables.items():  # degrees are spelled as CF spells them
            assert var.attrs.get("units") != "deg", name
            if name.endswith("_deg") or "_deg_" in name:
                assert var.attrs["units"] == "degree", name
    # the tables are indexed as the simulation's, by time_s
    assert p.to_pandas().index.name == s.to_pandas().index.name == "time_s"


def test_planar_file_keeps_the_simulation_names(planar):
    res, _ = planar
    d = res.to_xarray(per_interval=2)
    # phi_abs = phi_0p is the running sum of the relative angles (Eq. 47), as in simulations
    np.testing.assert_allclose(d["phi_abs"], np.cumsum(d["phi"].values, axis=1))
    np.testing.assert_allclose(d["phi_abs_deg"].isel(time=-1), [20.0, -10.0], atol=1e-9)
    assert "theta" not in d  # theta is the orbital angle everywhere in chainsat


def test_spatial_file_has_every_bodys_euler_angles(spatial):
    res, _ = spatial
    d = res.to_xarray(per_interval=2)
    assert d["euler_deg"].dims == ("time", "body", "angle")
    assert list(d["angle"].values) == ["pitch", "roll", "yaw"]
    # the hub ends on the target as given; the quaternions are unit
    np.testing.assert_allclose(d["euler_deg"].sel(body="hub").isel(time=-1),
                               np.degrees([0.0, ROLL, YAW]), atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(d["quaternion"].values, axis=-1), 1.0,
                               atol=1e-12)


@pytest.mark.parametrize("kind", ["planar", "spatial"])
def test_reported_balance_is_the_replayed_jacobi_change(kind, request, tmp_path):
    import xarray as xr

    res, rep = request.getfixturevalue(kind)
    res.to_netcdf(tmp_path / "m.nc", replay=rep)
    with xr.open_dataset(tmp_path / "m.nc") as d:
        d.load()
    # the simulation result's Jacobi integral along the replayed trajectory
    h = rep.sim.jacobi()
    dh = float(h[-1] - h[0])
    assert float(d["replay_jacobi_change"]) == pytest.approx(dh, rel=1e-12)
    assert float(d["replay_actuator_work"]) == pytest.approx(rep.work(), rel=1e-12)
    # work-energy theorem: what the actuators did is what the chain gained. The work is a
    # trapezoid sum on the replay's samples and the 3-D design has only 8 intervals (its
    # replay ends 0.05 deg off): measured 4e-6 planar, 9e-4 in 3-D
    rel_work, rel_design = {"planar": (1e-4, 1e-4), "spatial": (3e-3, 1e-2)}[kind]
    assert float(d["replay_actuator_work"]) == pytest.approx(dh, rel=rel_work)
    # so does the design's own power in the file, integrated over its time axis
    design = np.trapezoid(d["power"].sum("actuator").values, d["time"].values)
    assert design == pytest.approx(dh, rel=rel_design)


def test_replay_errors_in_the_file_are_the_replayed_state(planar, spatial):
    (p, p_rep), (s, s_rep) = planar, spatial
    # planar: each body's angle from the local vertical at T against the cumulated target
    err = np.abs(np.asarray(p_rep.sim.phi_abs)[-1] - np.cumsum(p.phi_target))
    np.testing.assert_allclose(p.to_xarray(replay=p_rep)["replay_attitude_error"], err,
                               atol=1e-12)
    # 3-D: the hub's replayed quaternion against the 3-2-1 angles as given
    q_end = np.asarray(s_rep.sim.y)[-1, :4]
    q_goal = rt.euler321_to_quat(0.0, ROLL, YAW)
    hub = 2.0 * math.acos(min(1.0, abs(float(q_end @ q_goal))))
    d = s.to_xarray(replay=s_rep)
    assert float(d["replay_attitude_error"].sel(body="hub")) == pytest.approx(hub, abs=1e-9)


def test_cli_report_prints_the_balance_for_both_kinds(tmp_path, capsys):
    import xarray as xr

    from chainsat.cli import main

    for model, to, extra in ((TWO_BODY, "phi0=20deg,phi1=-30deg", []),
                             (HUB_GIMBAL, "hub.roll=10deg,hub.yaw_deg=-5,instrument.q2=10deg",
                              ["--hinge-limit", "30deg", "--tolerance", "1deg"])):
        out = tmp_path / f"{model.stem}.nc"
        code = main(["maneuver", str(model), "--to", to, "--duration", "0.1orbit",
                     "--intervals", "8", "--out", str(out), *extra])
        text = capsys.readouterr().out
        assert code == 0 and "open-loop replay on the" in text
        line = next(x for x in text.splitlines() if x.strip().startswith("actuator work"))
        with xr.open_dataset(out) as d:
            assert d["replay_actuator_work"].attrs["units"] == "J"
            work, dh = float(d["replay_actuator_work"]), float(d["replay_jacobi_change"])
        assert line == (f"  actuator work {work:.6g} J, change of the Jacobi integral "
                        f"{dh:.6g} J")


def test_cli_html_report_of_a_three_dimensional_maneuver(tmp_path):
    pytest.importorskip("plotly")
    import json

    from chainsat.cli import main
    from chainsat.view.page import unpacked
    from chainsat.view.sections import maneuver_motion

    page = tmp_path / "m3d.html"
    code = main(["maneuver", str(HUB_GIMBAL), "--to",
                 "hub.roll=10deg,hub.yaw_deg=-5,instrument.q2=10deg", "--duration", "0.1orbit",
                 "--intervals", "6", "--no-replay", "--html", str(page)])
    assert code == 0 and page.stat().st_size > 100_000
    data = json.loads(unpacked(page.read_text(encoding="utf-8"), "chainsat-data"))
    assert [d["kind"] for d in data.values()] == ["model", "motion"]
    sc = chainsat.load(HUB_GIMBAL)
    res = maneuver(sc, {"hub.roll": ROLL, "hub.yaw": YAW, "instrument.q2": NOD},
                   0.1 * sc.orbit.period, intervals=6)
    motion = maneuver_motion(res)
    angles = motion.panels[0].series
    assert angles["hub roll"][-1] == pytest.approx(10.0, abs=1e-9)
    assert angles["hub roll target"][0] == pytest.approx(10.0, abs=1e-9)
    # the drawn hub ends in the attitude asked for: body -> F_t rotation of the 3-2-1 angles
    np.testing.assert_allclose(motion.pose.rotations[-1, 0],
                               rt.quat_to_matrix(rt.euler321_to_quat(0.0, ROLL, YAW)),
                               atol=1e-9)
    assert motion.pose.n_samples == motion.t.size

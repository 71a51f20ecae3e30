"""``chainsat simulate``: outputs, exit status and partial files."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from chainsat.cli import main
from chainsat.commands import simulate as cmd
from chainsat.errors import SimulationError
from chainsat.io.model_file import load, loads
from chainsat.simulation import Inputs
from tests.strategies import TABLE1

# Table 1 violates the triangle inequality; the CLI warns, which is not under test here.
pytestmark = pytest.mark.filterwarnings("ignore::chainsat.errors.NonPhysicalInertiaWarning")


def test_writes_netcdf_csv_and_figure(tmp_path, capsys):
    nc, csv, png = tmp_path / "run.nc", tmp_path / "run.csv", tmp_path / "fig3.png"
    code = main(["simulate", str(TABLE1), "--orbits", "0.5", "--out", str(nc), "--csv",
                 str(csv), "--plot", str(png), "--no-progress"])
    assert code == 0
    out = capsys.readouterr().out
    assert "status: complete" in out and "Jacobi" in out
    ds = xr.open_dataset(nc)
    assert ds.attrs["model"] == "exact" and ds.attrs["complete"] == 1
    assert ds.attrs["rtol"] == 1e-10
    assert ds["phi_abs_deg"].attrs["units"] == "degree"  # UDUNITS has no "deg"
    assert ds["hinge_force_t1_eq31"].attrs["units"] == "N"
    np.testing.assert_allclose(ds["phi_abs_deg"].values[0], [2.5, 5.0, 7.5, 10.0, 12.5])
    ds.close()
    df = pd.read_csv(csv, comment="#", index_col=0)
    assert df.index.name == "time_s" and "phi_abs_deg[B3]" in df.columns
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig3.png", "run.csv", "run.nc"]


def test_command_line_initial_conditions(tmp_path):
    nc = tmp_path / "run.nc"
    code = main(["simulate", str(TABLE1), "--orbits", "0.05", "--out", str(nc),
                 "--phi-deg", "1,2,3,4,5", "--dphi-dtheta", "0,0.1,0,0,0",
                 "--angles", "absolute", "--model", "paper", "--no-progress"])
    assert code == 0
    ds = xr.open_dataset(nc)
    np.testing.assert_allclose(ds["phi_abs_deg"].values[0], [1, 2, 3, 4, 5])
    np.testing.assert_allclose(ds["dphi_abs_dtheta"].values[0], [0, 0.1, 0, 0, 0], atol=1e-15)
    assert ds.attrs["model"] == "paper"
    # the stored model file carries the state used, not the file's [initial] (2.5 deg each)
    stored = loads(ds.attrs["spacecraft_toml"])
    ds.close()
    phi, rate = stored.initial.relative()
    np.testing.assert_allclose(phi, np.radians([1.0, 1.0, 1.0, 1.0, 1.0]), rtol=1e-15)
    np.testing.assert_allclose(rate, [0.0, 0.1, -0.1, 0.0, 0.0], rtol=0, atol=1e-16)
    assert load(TABLE1).initial.relative()[0] == pytest.approx(np.radians([2.5] * 5))


def _one_body(tmp_path):
    model = tmp_path / "single.toml"
    model.write_text("[orbit]\nperiod_s = 5400.0\n\n[[body]]\nmass_kg = 100\n"
                     "inertia_kg_m2 = [300, 900, 1100]\n")
    return model


def test_one_body_terms_report_and_files(tmp_path, capsys):
    # used to end in ZeroDivisionError (exit 1) before anything was written
    model = _one_body(tmp_path)
    nc, png, csv = tmp_path / "s.nc", tmp_path / "s.png", tmp_path / "s.csv"
    code = main(["simulate", str(model), "--orbits", "3", "--terms", "--out", str(nc),
                 "--plot", str(png), "--csv", str(csv), "--no-progress"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "one body: no relative rates" in captured.out and "coincide" in captured.out
    assert "Traceback" not in captured.err and "warning" not in captured.err
    # at rest in its equilibrium, the body stays there for the 3 orbits of 5400 s
    ds = xr.open_dataset(nc)
    assert float(ds["time"].values[-1]) == pytest.approx(3 * 5400.0)
    np.testing.assert_array_equal(ds["phi_abs"].values, 0.0)
    ds.close()
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert len(pd.read_csv(csv, comment="#", index_col=0)) == 601


def test_one_body_other_reports(tmp_path, capsys):
    # a pendulum from 5 deg: the terms exist but neither rate term; no hinges; at rest, no line
    model = _one_body(tmp_path)
    code = main(["simulate", str(model), "--orbits", "3", "--phi-deg", "5", "--terms",
                 "--hinge-loads", "--compare", "paper", "--no-progress"])
    out = capsys.readouterr().out
    assert code == 0
    assert "one body: no relative rates" in out and "no hinge loads" in out
    assert "paper vs exact" in out
    code = main(["simulate", str(model), "--orbits", "3", "--band", "0.1,1", "--spectrum", "2",
                 "--no-progress"])
    out = capsys.readouterr().out
    assert code == 0 and "no spectral line" in out


def test_files_are_written_before_a_report_fails(tmp_path, monkeypatch, capsys):
    def broken(res):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(cmd, "terms_report", broken)
    nc, png, csv = tmp_path / "s.nc", tmp_path / "s.png", tmp_path / "s.csv"
    code = main(["simulate", str(TABLE1), "--orbits", "0.2", "--terms", "--hinge-loads",
                 "--out", str(nc), "--plot", str(png), "--csv", str(csv), "--no-progress"])
    captured = capsys.readouterr()
    assert code == 1
    assert "--terms report failed" in captured.err and "ZeroDivisionError" in captured.err
    assert "B3-B4" in captured.out  # the other reports still ran
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv", "s.nc", "s.png"]
    for line in ("wrote " + str(nc), "wrote " + str(csv), "wrote " + str(png)):
        assert line in captured.err  # file messages go to stderr: stdout is the report
    ds = xr.open_dataset(nc)
    assert ds.attrs["complete"] == 1
    np.testing.assert_allclose(ds["orbits"].values[-1], 0.2)
    ds.close()


@pytest.mark.parametrize(("flags", "field"), [
    (["--phi-deg", "1,2"], "--phi-deg"),
    (["--band", "1,0.5"], "--band"),  # checked before the run, not after writing
    (["--spectrum", "-2"], "--spectrum"),
])
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, flags, field):
    nc = tmp_path / "run.nc"
    code = main(["simulate", str(TABLE1), *flags, "--out", str(nc), "--no-progress"])
    assert code == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("fail", "expected"), [("failed", 3), ("interrupted", 130)])
def test_partial_run_writes_file_marked_incomplete(tmp_path, monkeypatch, capsys, fail,
                                                   expected):
    real = cmd.simulate

    def broken(sc, times=None, model="exact", **kw):
        t = 0.3 * sc.orbit.period

        def torque(tt: float, p: np.ndarray, dp: np.ndarray) -> np.ndarray:
            if tt > t:
                if fail == "failed":
                    return np.full(5, np.nan)
                raise KeyboardInterrupt
            return np.zeros(5)

        kw["inputs"] = Inputs(torque)
        return real(sc, times, model, **kw)

    monkeypatch.setattr(cmd, "simulate", broken)
    nc = tmp_path / "run.nc"
    code = main(["simulate", str(TABLE1), "--orbits", "1", "--out", str(nc), "--no-progress"])
    assert code == expected
    captured = capsys.readouterr()
    assert f"wrote {nc} (NetCDF-4) [INCOMPLETE]" in captured.err
    ds = xr.open_dataset(nc)
    assert ds.attrs["complete"] == 0 and ds.attrs["status"] == fail
    assert 0.25 < float(ds["orbits"].values[-1]) <= 0.3 + 1e-9
    ds.close()


def test_simulation_error_without_partial_propagates(monkeypatch):
    def boom(*a, **k):
        raise SimulationError("no partial", partial=None)

    monkeypatch.setattr(cmd, "simulate", boom)
    assert main(["simulate", str(TABLE1), "--no-progress"]) == 3


def test_reports(capsys):
    code = main(["simulate", str(TABLE1), "--orbits", "0.5", "--no-progress", "--terms",
                 "--hinge-loads", "--compare", "paper", "--spectrum", "2", "--band", "0.1,1"])
    assert code == 0
    out = capsys.readouterr().out
    for text in ("spectral lines", "between 0.1 and 1", "|quadratic| / |gravity|", "B3-B4",
                 "paper vs exact"):
        assert text in out

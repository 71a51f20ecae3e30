"""Flag values are checked before any work: one line, exit 2, never a traceback (fuzzed)."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from chainsat.cli import main
from tests.strategies import TABLE1

_NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**30), 10**30).map(str),
    st.sampled_from(["", " ", "1 5", "1,,2", ",", "1e12", "-5", "0", "nan", "inf", "1e-300",
                     "99999999999999999999999", "x", "1,2,3,4,5", "2.5,2.5,2.5,2.5,2.5",
                     "1e300,0,0,0,0", "\x00", "\n"]),
)
_FLAGS = {
    "simulate": ["--orbits", "--samples-per-orbit", "--rtol", "--atol", "--phi-deg",
                 "--dphi-dtheta", "--body-torque", "--hinge-torque", "--spectrum", "--band"],
    "sweep": ["--orbits", "--samples-per-orbit", "--rtol", "--seed", "--samples", "--workers",
              "--vary", "--grid", "--scheduler"],
}


def _long_but_valid(flag: str, value: str) -> bool:
    """A valid request for a long run (100,000 orbits): accepted by design, too slow here."""
    limits = {"--orbits": 1.0, "--samples-per-orbit": 1e4, "--samples": 20, "--workers": 2}
    try:
        x = float(value)
    except ValueError:
        return False
    return flag in limits and math.isfinite(x) and x > limits[flag]


def _run(argv: list[str], capsys) -> tuple[int, str]:
    code = main(argv)
    err = capsys.readouterr().err
    return code, err


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(flag=st.sampled_from(_FLAGS["simulate"]), value=_NUMBERS)
def test_simulate_flag_values(tmp_path, capsys, flag, value):
    assume(not _long_but_valid(flag, value))
    argv = ["simulate", str(TABLE1), "--orbits", "0.01", "--no-progress", flag, value,
            "--out", str(tmp_path / "r.nc")]
    code, err = _run(argv, capsys)
    assert code in (0, 1, 2, 3), err  # 1: an extra report failed, in one line
    errors = [ln for ln in err.splitlines() if ln.startswith("chainsat")]
    if code == 2:
        assert len(errors) == 1 and len(errors[0]) < 1000, err
    assert "Traceback" not in err


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(flag=st.sampled_from(["--orbits", "--samples-per-orbit", "--rtol", "--seed",
                             "--samples", "--workers"]), value=_NUMBERS)
def test_sweep_flag_values(tmp_path, capsys, flag, value):
    assume(not _long_but_valid(flag, value))
    argv = ["sweep", str(TABLE1), "--vary", "B1.mass_kg=uniform(20,40)", "--samples", "2",
            "--workers", "1", "--no-progress", flag, value, "--out", str(tmp_path / "s.nc")]
    if flag in ("--orbits", "--samples-per-orbit", "--rtol"):
        argv += ["--analysis", "modes"]
    code, err = _run(argv, capsys)
    assert code in (0, 2), err
    assert "Traceback" not in err and len(err.splitlines()) <= 2, err


@pytest.mark.parametrize(("argv", "words"), [
    (["--orbits", "1e12"], ["--orbits", "must be at most 1e+06 orbits"]),
    (["--orbits", "1e6", "--samples-per-orbit", "1000"], ["orbits * samples_per_orbit", "GB"]),
    (["--samples-per-orbit", "-5"], ["--samples-per-orbit", "must be >= 1"]),
    (["--phi-deg", "1 5"], ["--phi-deg", "separate the values with commas"]),
    (["--phi-deg", "1,,2,3,4,5"], ["--phi-deg", "item 2 is empty"]),
    (["--backend", "compiled", "--method", "RK45"], ["method", "DOP853 only"]),
    (["--plot", "x.xyz"], ["--plot", "unknown figure format 'xyz'"]),
    (["--out", ""], ["--out", "must be a file name"]),
])
def test_simulate_refusals(tmp_path, capsys, argv, words):
    code, err = _run(["simulate", str(TABLE1), "--no-progress", *argv], capsys)
    assert code == 2
    line = [ln for ln in err.splitlines() if ln.startswith("chainsat")]
    assert len(line) == 1 and all(w in line[0] for w in words), err
    assert "usage:" not in err  # argparse errors are one line too


@pytest.mark.parametrize(("argv", "words"), [
    (["--vary", "B1.mass_kg=normal(30,-1)"], ["normal", "spread >= 0"]),
    (["--vary", "B1.mass_kg=lognormal(0,-1)"], ["lognormal", "spread >= 0"]),
    (["--vary", "B1.mass_kg=uniform(5,1)"], ["lo < hi"]),
    (["--vary", "B1.mass_kg=uniform(0,inf)"], ["finite"]),
    (["--vary", "B1.mass_kg=uniform(1,5)", "--seed", "-1"], ["--seed", ">= 0"]),
    (["--vary", "B1.mass_kg=uniform(1,5)", "--seed", "99999999999999999999999"],
     ["--seed", "2**63 - 1"]),
    (["--grid", "B1.mass_kg=1,2", "--scheduler", "garbage"], ["scheduler", "tcp://"]),
    (["--grid", "B1.mass_kg=1,2", "--rtol", "-1"], ["--rtol"]),
    (["--grid", "B1.mass_kg=1,2", "--rtol", "nan"], ["--rtol"]),
    (["--grid", "B1.mass_kg=1,2", "--plot", "m.xyz"], ["--plot", "xyz"]),
])
def test_sweep_refusals(tmp_path, capsys, monkeypatch, argv, words):
    monkeypatch.chdir(tmp_path)  # relative paths (m.xyz) stay inside the test's directory
    out = tmp_path / "s.nc"
    code, err = _run(["sweep", str(TABLE1), "--samples", "3", "--no-progress", *argv, "--out",
                      str(out)], capsys)
    assert code == 2
    line = [ln for ln in err.splitlines() if ln.startswith("chainsat")]
    assert len(line) == 1 and all(w in line[0] for w in words), err
    assert not out.exists()


def test_arithmetic_fault_sample_is_recorded_and_the_sweep_goes_on(tmp_path, capsys):
    import xarray as xr

    out = tmp_path / "s.nc"
    # the integrator's arithmetic breaks for the tiny atol on zero rates, not the model
    code = main(["sweep", str(TABLE1), "--grid", "B1.mass_kg=1e-300,30", "--analysis",
                 "response", "--orbits", "0.05", "--workers", "1", "--no-progress", "--out",
                 str(out)])
    assert code == 0, capsys.readouterr().err
    with xr.open_dataset(out) as ds:
        ok = ds["ok"].values.tolist()
        status = [str(s) for s in ds["status"].values]
        assert ok == [False, True]
        assert "mass_kg" in status[0] and math.isfinite(float(ds["peak_abs_deg"][1, 0]))

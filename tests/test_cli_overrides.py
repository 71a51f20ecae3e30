"""Flag values read as the project's one-line errors, and ``--eccentricity`` in place of the
model file's."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

import chainsat
from chainsat import OutputTimes
from chainsat.cli import main
from chainsat.errors import NonPhysicalInertiaWarning
from chainsat.floquet import floquet
from chainsat.simulation.spatial import Solver
from tests.strategies import TABLE1

ECCENTRIC = TABLE1.parent / "eccentric_resonance.toml"


def _error_line(argv: list[str], capsys) -> str:
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err and "usage:" not in err
    lines = [ln for ln in err.splitlines() if ln.startswith("chainsat")]
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize(("argv", "line"), [
    # a value that starts like a negative number is the flag's value, not an unknown option
    (["simulate", "MODEL", "--orbits", "-1orbit"],
     "chainsat: error: --orbits = '-1orbit': must be > 0 orbits (a finite number)"),
    (["simulate", "MODEL", "--orbits", "-1"],
     "chainsat: error: --orbits = '-1': must be > 0 orbits (a finite number)"),
    (["simulate", "MODEL", "--orbits", "10s"],
     "chainsat: error: --orbits = '10s': expected a number of orbits (10 or 10orbits)"),
    (["simulate", "MODEL", "--atol", "-1e-3"],
     "chainsat: error: --atol = '-1e-3': must be a finite number > 0"),
    (["simulate", "MODEL", "--samples-per-orbit", "-.5"],
     "chainsat: error: --samples-per-orbit = '-.5': expected an integer"),
    (["simulate", "MODEL", "--phi-deg", "-inf"],
     "chainsat: error: --phi-deg = '-inf': item 1 is not finite"),
    (["simulate", "MODEL", "--eccentricity", "1"],
     "chainsat: error: --eccentricity = '1': must be in [0, 1) (a closed orbit; 0 is circular)"),
    (["simulate", "MODEL", "--eccentricity", "-0.1"],
     "chainsat: error: --eccentricity = '-0.1': must be in [0, 1) (a closed orbit; 0 is "
     "circular)"),
    (["stability", "MODEL", "--eccentricity", "nan"],
     "chainsat: error: --eccentricity = 'nan': must be in [0, 1) (a closed orbit; 0 is "
     "circular)"),
    (["stability", "MODEL", "--rtol", "1e-2"],
     "chainsat: error: --rtol = '1e-2': must be in (0, 1e-3)"),
    (["sweep", "MODEL", "--orbits", "-2orbits", "--out", "s.nc"],
     "chainsat: error: --orbits = '-2orbits': must be > 0 orbits (a finite number)"),
])
def test_bad_flag_values_are_one_line_naming_flag_value_and_rule(argv, line, capsys, tmp_path,
                                                                   monkeypatch):
    monkeypatch.chdir(tmp_path)  # nothing may be written, but if it were: here
    argv = [str(TABLE1) if a == "MODEL" else a for a in argv]
    assert _error_line(argv, capsys) == line
    assert list(tmp_path.iterdir()) == []


def test_an_eccentricity_that_puts_the_perigee_inside_the_planet_names_the_flag(tmp_path,
                                                                                 capsys):
    model = tmp_path / "m.toml"  # a semi-major axis of 7000 km: e = 0.5 gives 3500 km perigee
    model.write_text(TABLE1.read_text().replace("altitude_km = 400.0", "radius_km = 7000.0"))
    line = _error_line(["-q", "simulate", str(model), "--eccentricity", "0.5"], capsys)
    assert line.startswith("chainsat: error: --eccentricity = 0.5: with the model's "
                           "orbit.radius_km = 7000.0: perigee 3500.0 km")


def _with_eccentricity(tmp_path, e: float):
    """Table 1 with ``eccentricity = e`` written into its model file."""
    text = TABLE1.read_text()
    assert "altitude_km = 400.0\n" in text
    path = tmp_path / "table1_e.toml"
    path.write_text(text.replace("altitude_km = 400.0\n",
                                 f"altitude_km = 400.0\neccentricity = {e!r}\n"))
    return chainsat.load(path)


def test_simulate_eccentricity_flag_equals_the_model_file_with_that_eccentricity(tmp_path,
                                                                                  capsys):
    out = tmp_path / "cli.nc"
    code = main(["-q", "simulate", str(TABLE1), "--eccentricity", "0.1", "--orbits", "0.05",
                 "--no-progress", "--out", str(out)])
    stdout = capsys.readouterr().out
    assert code == 0
    echo = [ln for ln in stdout.splitlines() if ln.startswith("table1:")]
    assert echo == [echo[0]] and "model, orbit e = 0.1," in echo[0]  # says which orbit
    sc = _with_eccentricity(tmp_path, 0.1)
    api = chainsat.simulate(sc, OutputTimes(0.05, 200)).to_xarray()
    with xr.open_dataset(out) as cli:
        assert cli.attrs["setting_eccentricity"] == "0.1"
        assert cli.attrs["spacecraft_toml"] == api.attrs["spacecraft_toml"]
        assert set(cli.data_vars) == set(api.data_vars)
        for name in api.data_vars:
            np.testing.assert_array_equal(cli[name].values, api[name].values, err_msg=name)


def test_stability_eccentricity_flag_equals_the_model_file_with_that_eccentricity(tmp_path,
                                                                                   capsys):
    assert main(["-q", "stability", str(ECCENTRIC), "--eccentricity", "0.03", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    text = ECCENTRIC.read_text()
    assert "eccentricity = 0.02" in text
    path = tmp_path / "e.toml"
    path.write_text(text.replace("eccentricity = 0.02", "eccentricity = 0.03"))
    # the command's solver: rtol 1e-11 (its default), atol = rtol * 1e-2
    ref = floquet(chainsat.load(path), Solver(rtol=1e-11, atol=1e-11 * 1e-2)).to_dict()
    assert doc["eccentricity"] == 0.03
    np.testing.assert_array_equal(doc["multipliers_real"], ref["multipliers_real"])
    np.testing.assert_array_equal(doc["multipliers_imag"], ref["multipliers_imag"])


def test_inertia_warning_once_per_command_line_even_when_every_warning_is_shown(tmp_path):
    # load, its --eccentricity copy and that copy's --phi-deg copy: one model, one warning
    with pytest.warns(NonPhysicalInertiaWarning) as rec:  # records every warning given
        code = main(["simulate", str(TABLE1), "--eccentricity", "0.05", "--phi-deg",
                     "1,0,0,0,0", "--orbits", "0.02", "--no-progress", "--out",
                     str(tmp_path / "r.nc")])
    assert code == 0
    assert [w.category for w in rec].count(NonPhysicalInertiaWarning) == 1


def _e(x: float) -> str:
    return f"{x:.0e}".replace("e-0", "e-")  # 1e-9 as the help writes it


def test_sweep_help_states_its_lighter_defaults_and_simulates(capsys):
    from chainsat.cli import build_parser

    sim = build_parser("simulate").parse_args(["simulate", "m.toml"])
    swp = build_parser("sweep").parse_args(["sweep", "m.toml", "--out", "s.nc"])
    assert main(["sweep", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())  # argparse wraps the lines
    assert (f"chainsat simulate's ({sim.orbits:g} orbits, {sim.samples_per_orbit} samples per "
            f"orbit, rtol {_e(sim.rtol)})") in text
    assert f"response length in orbits (default {swp.orbits:g})" in text
    assert f"(default {swp.samples_per_orbit}; simulate: {sim.samples_per_orbit})" in text
    assert f"(default {_e(swp.rtol)}; simulate: {_e(sim.rtol)})" in text

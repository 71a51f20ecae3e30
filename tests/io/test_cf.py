"""Every NetCDF file chainsat writes follows the CF conventions (a small checker of the rules).

The checker reads the files raw (``decode_cf=False``: attributes as stored) and applies the CF
rules chainsat promises (docs/conventions.md): a ``Conventions`` attribute naming CF, a
``history`` line with the chainsat version and the command line, a ``long_name`` on every
variable and coordinate, UDUNITS-valid ``units`` on every numeric variable (flag variables
excepted: CF 3.5), consistent ``flag_values``/``flag_meanings``, and no ``_FillValue`` on
coordinate variables (CF 2.5.1). Units are parsed with pyudunits2 (the UDUNITS-2 grammar and
unit database), not against a list of our own.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import chainsat
from chainsat.cli import main
from chainsat.io.netcdf import CONVENTIONS, version
from tests.strategies import TABLE1

pyudunits2 = pytest.importorskip("pyudunits2")
TWO_BODY = TABLE1.parent / "two_body_sec7.toml"


@pytest.fixture(scope="module")
def units_system():
    return pyudunits2.UnitSystem.from_udunits2_xml()


#: Variables that have no single unit, so CF asks for none: the three-dimensional run's raw
#: state vector mixes quaternion components, angles and rates (its layout is documented).
MIXED_UNITS = {"state"}


def cf_problems(path, units_system) -> list[str]:
    """What in the file at ``path`` breaks the CF rules above (empty: none)."""
    problems = []
    with xr.open_dataset(path, decode_cf=False) as ds:
        conventions = str(ds.attrs.get("Conventions", ""))
        if not conventions.startswith("CF-"):
            problems.append(f"Conventions = {conventions!r}")
        history = str(ds.attrs.get("history", ""))
        if f"chainsat {version()}" not in history:
            problems.append(f"history {history!r} does not name chainsat {version()}")
        coordinates = set(ds.dims) & set(ds.variables)
        for var in ds.variables.values():
            coordinates |= set(str(var.attrs.get("coordinates", "")).split())
        for name, var in ds.variables.items():
            attrs = var.attrs
            if not str(attrs.get("long_name", "")).strip():
                problems.append(f"{name}: no long_name")
            is_flag = "flag_values" in attrs
            if is_flag:
                values = np.atleast_1d(attrs["flag_values"])
                meanings = str(attrs.get("flag_meanings", "")).split()
                if len(values) != len(meanings):
                    problems.append(f"{name}: {len(values)} flag_values, {len(meanings)} "
                                    "flag_meanings")
                # xarray shows a stored int8 flag as bool even raw (its "dtype" attribute)
                stored = np.dtype(np.int8) if var.dtype == bool else var.dtype
                if values.dtype != stored:
                    problems.append(f"{name}: flag_values {values.dtype} != {stored}")
            numeric = var.dtype.kind in "iuf"
            if numeric and not is_flag and "units" not in attrs and name not in MIXED_UNITS:
                problems.append(f"{name}: no units")
            if "units" in attrs:
                try:
                    units_system.unit(str(attrs["units"]))
                except Exception as err:  # pyudunits2 raises several kinds
                    problems.append(f"{name}: units {attrs['units']!r} not UDUNITS ({err})")
            if name in coordinates and "_FillValue" in attrs:
                problems.append(f"{name}: coordinate with _FillValue")
    return problems


def test_the_checker_finds_what_plain_xarray_leaves_out(tmp_path, units_system):
    # A Dataset written by xarray itself: NaN _FillValue on the float coordinate, no CF
    # attributes, a variable without units and one with units UDUNITS does not know.
    ds = xr.Dataset({"a": ("x", [1.0, 2.0], {"long_name": "a"}),
                     "b": ("x", [1.0, 2.0], {"long_name": "b", "units": "deg"})},
                    coords={"x": ("x", [0.0, 1.0], {"units": "s"})})
    path = tmp_path / "plain.nc"
    ds.to_netcdf(path)
    found = "\n".join(cf_problems(path, units_system))
    for expected in ("Conventions", "history", "x: no long_name", "a: no units",
                     "b: units 'deg'", "x: coordinate with _FillValue"):
        assert expected in found


def _written(tmp_path) -> dict[str, tuple[list[str], object]]:
    return {
        "simulate": (["simulate", str(TABLE1), "--orbits", "0.05", "--hinge-loads",
                      "--no-progress"], tmp_path / "run.nc"),
        "simulate 3-D": (["simulate", str(TABLE1.parent / "boom_gimbal.toml"), "--orbits",
                          "0.02", "--no-progress"], tmp_path / "run3d.nc"),
        "sweep grid": (["sweep", str(TABLE1), "--grid", "B1-B2.stiffness_N_m_per_rad=0:1:2",
                        "--grid", "B1.mass_kg=20,40", "--analysis", "both", "--orbits",
                        "0.05", "--workers", "1", "--no-progress"], tmp_path / "grid.nc"),
        "sweep monte carlo": (["sweep", str(TABLE1), "--vary",
                               "initial.phi_deg[0]=normal(0,1)", "--vary",
                               "orbit.altitude_km=uniform(400,600)", "--samples", "3",
                               "--workers", "1", "--no-progress"], tmp_path / "mc.nc"),
    }


@pytest.mark.parametrize("command", ["simulate", "simulate 3-D", "sweep grid",
                                     "sweep monte carlo"])
def test_every_file_the_cli_writes_follows_cf(tmp_path, units_system, command, capsys):
    argv, path = _written(tmp_path)[command]
    assert main([*argv, "--out", str(path)]) == 0
    assert cf_problems(path, units_system) == []
    with xr.open_dataset(path) as ds:
        assert ds.attrs["Conventions"] == CONVENTIONS
        # history records the command as given, output path included
        assert f"chainsat {argv[0]} " in ds.attrs["history"]
        assert str(path) in ds.attrs["history"]


def test_sweep_coordinates_carry_their_fields_units(tmp_path):
    path = _written(tmp_path)["sweep grid"][1]
    argv = _written(tmp_path)["sweep grid"][0]
    assert main([*argv, "--out", str(path)]) == 0
    with xr.open_dataset(path) as ds:
        assert ds["B1-B2.stiffness_N_m_per_rad"].attrs["units"] == "N m/rad"
        assert ds["B1.mass_kg"].attrs["units"] == "kg"
        assert ds["peak_abs_deg"].attrs["units"] == "degree"


def test_maneuver_file_follows_cf(tmp_path, units_system):
    pytest.importorskip("casadi")
    path = tmp_path / "man.nc"
    assert main(["maneuver", str(TWO_BODY), "--to", "phi1=5deg", "--duration", "600s",
                 "--intervals", "10", "--no-replay", "--out", str(path)]) == 0
    assert cf_problems(path, units_system) == []


@pytest.mark.parametrize("engine", ["h5netcdf", "scipy"])
def test_python_api_files_follow_cf(tmp_path, units_system, table1, engine):
    pytest.importorskip(engine)
    res = chainsat.simulate(table1, 0.05)
    path = tmp_path / f"api-{engine}.nc"
    assert res.to_netcdf(path, engine=engine) == engine
    assert cf_problems(path, units_system) == []
    with xr.open_dataset(path) as ds:
        assert "Python API" in ds.attrs["history"]


def test_modal_dataset_written_by_the_cf_writer_follows_cf(tmp_path, units_system, table1):
    from chainsat.io.netcdf import write

    path = tmp_path / "modes.nc"
    write(chainsat.modes(table1).to_xarray(), path)
    assert cf_problems(path, units_system) == []

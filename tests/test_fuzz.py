"""A fixed-seed fuzz of the whole model schema: 3-D hinges, quaternions, trees, eccentric orbits.

``tests/io/test_fuzz_model.py`` mutates the planar Table 1 file; this one starts from every
bundled example (ball joints, universal gimbals, a tree, an eccentric orbit) and mutates the
fields only those use: hinge kinds and axes, quaternion and hinge-coordinate initial states,
parents, eccentricities and anomalies, with values chosen at the edges (huge TOML integers,
subnormals, 1e308, NaN axes, unreachable angles).

The property, for every file: ``chainsat.load`` returns a Spacecraft whose initial state and
linear model can be built (``chainsat modes`` does both), or raises ModelError whose message is
one line, names the file and a field (never the catch-all "malformed model"); nothing else is
raised. ``CHAINSAT_FUZZ_FILES`` sets the corpus size (default 240, a few seconds).
"""

from __future__ import annotations

import copy
import os
import random
import warnings
from pathlib import Path

import pytest
import tomli_w

import chainsat
from chainsat import examples
from chainsat.dynamics.coordinates import StateLayout, initial_state
from chainsat.errors import ModelError, SimulationError
from chainsat.io import model_file

CORPUS = int(os.environ.get("CHAINSAT_FUZZ_FILES", "240"))
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # Table 1's inertias break the triangle inequality
    BASES = {name: model_file.to_dict(chainsat.load(examples.path(name)))
             for name in examples.names()}

_EDGE_NUMBERS = [0, -1, 1, 0.5, -0.0, 1e308, -1e308, 5e-324, 1e-300, 1e24, 9223372036854775807,
                 10**400, -(10**400), float("inf"), float("nan"), 359.99, -42.29, 1e-12]
_AXES = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0],
         [float("nan"), 0.0, 1.0], [1.0, 1.0, 0.0], [1e308, 1e308, 0.0], [5e-324, 0.0, 0.0]]
_QUATERNIONS = [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.9659, 0.0, 0.2588, 0.0],
                [1e308, 0.0, 0.0, 0.0], [5e-324, 0.0, 0.0, 0.0], [0.5, 0.5, 0.5, 0.5]]
_KINDS = ["revolute", "universal", "spherical", "fixed", "prismatic", 3]


def _edit_orbit(rng: random.Random, doc: dict) -> None:
    orbit = doc["orbit"]
    key = rng.choice(["eccentricity", "true_anomaly_deg", "kind"])
    if key == "kind":
        for k in ("rate_rad_s", "period_s", "radius_km", "altitude_km"):
            orbit.pop(k, None)
        orbit[rng.choice(["rate_rad_s", "period_s", "radius_km", "altitude_km"])] = rng.choice(
            [*_EDGE_NUMBERS, 1e-3, 5400.0, 7000.0, 1e-300])
        orbit.setdefault("eccentricity", rng.choice([0.0, 0.5, 0.99]))
    else:
        orbit[key] = rng.choice([*_EDGE_NUMBERS, 0.999999, 0.3])


def _edit_hinge(rng: random.Random, doc: dict) -> None:
    if not doc.get("hinge"):
        return
    hinge = rng.choice(doc["hinge"])
    action = rng.randrange(4)
    if action == 0:
        hinge["kind"] = rng.choice(_KINDS)
        hinge.pop("axis", None)
        hinge.pop("axes", None)
        if hinge["kind"] == "universal":
            hinge["axes"] = [rng.choice(_AXES), rng.choice(_AXES)]
        elif hinge["kind"] == "revolute" and rng.random() < 0.7:
            hinge["axis"] = rng.choice(_AXES)
    elif action == 1:
        if hinge.get("kind") == "universal":
            hinge["axes"][rng.randrange(2)] = rng.choice(_AXES)
        else:
            hinge["axis"] = rng.choice(_AXES)
    elif action == 2:
        key = rng.choice(["stiffness_N_m_per_rad", "damping_N_m_s_per_rad"])
        hinge[key] = rng.choice([*_EDGE_NUMBERS, [1.0, 2.0], [1.0, 2.0, 3.0], 1e15, 1e16])
    else:
        hinge["at_m"] = [rng.choice([*_EDGE_NUMBERS, 0.5]) for _ in range(3)]


def _edit_initial(rng: random.Random, doc: dict) -> None:
    n = len(doc["body"])
    form = rng.randrange(3)
    if form == 0:
        doc["initial"] = {"quaternion": [list(rng.choice(_QUATERNIONS)) for _ in range(n)]}
        if rng.random() < 0.5:
            doc["initial"]["omega_rad_s"] = [[rng.choice(_EDGE_NUMBERS[:6]) for _ in range(3)]
                                             for _ in range(n)]
    elif form == 1:
        hinge_deg = []
        for h in doc.get("hinge", []):
            dof = {"universal": 2, "spherical": 3, "fixed": 0}.get(h.get("kind"), 1)
            hinge_deg.append([rng.choice(_EDGE_NUMBERS) for _ in range(dof)])
        doc["initial"] = {"attitude_deg": [rng.choice(_EDGE_NUMBERS) for _ in range(3)],
                          "hinge_deg": hinge_deg}
    else:
        doc["initial"] = {"phi_deg": [rng.choice([0.0, 5.0, -42.29, 10**400, 1e308])
                                      for _ in range(n)]}


def _edit_body(rng: random.Random, doc: dict) -> None:
    k = rng.randrange(len(doc["body"]))
    body = doc["body"][k]
    key = rng.choice(["inertia_kg_m2", "mass_kg", "parent", "c_m", "l_m"])
    if key == "inertia_kg_m2":
        moments = list(body["inertia_kg_m2"]) if isinstance(body["inertia_kg_m2"][0], float) \
            else [1.0, 1.0, 1.0]
        moments[rng.randrange(3)] = rng.choice(_EDGE_NUMBERS)
        body[key] = moments
    elif key == "parent":
        body[key] = rng.choice([b["name"] for b in doc["body"]] + ["nobody", ""])
    elif key in ("c_m", "l_m"):
        body[key] = [rng.choice([*_EDGE_NUMBERS[:6], 1e6, 1e7]) for _ in range(3)]
    else:
        body[key] = rng.choice(_EDGE_NUMBERS)


def mutate(rng: random.Random) -> bytes:
    """One model file: a bundled example with one to three schema-aware edits."""
    doc = copy.deepcopy(BASES[rng.choice(sorted(BASES))])
    for _ in range(rng.randint(1, 3)):
        rng.choice([_edit_orbit, _edit_hinge, _edit_initial, _edit_body])(rng, doc)
    try:
        return tomli_w.dumps(doc).encode("utf-8")
    except (TypeError, ValueError):
        return tomli_w.dumps(BASES["boom_gimbal"]).encode("utf-8")


def check(path: Path) -> str:
    """What ``chainsat modes`` does with the file, short of printing: 'accepted' or 'refused'."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            sc = chainsat.load(path)
            initial_state(sc, StateLayout.from_spacecraft(sc))
        except ModelError as err:
            text = str(err)
            assert "\n" not in text and len(text) < 1000, text
            assert text.startswith(str(path)), text
            assert "malformed model" not in text, text
            return "refused"
        try:
            chainsat.linearize(sc, warn=False).modes()
        except (ModelError, SimulationError) as err:
            assert "\n" not in str(err), str(err)
        return "accepted"


def test_fixed_seed_schema_fuzz(tmp_path):
    rng = random.Random(20261221)
    outcomes = []
    for i in range(CORPUS):
        path = tmp_path / f"case{i}.toml"
        path.write_bytes(mutate(rng))
        outcomes.append(check(path))
    assert outcomes.count("refused") > CORPUS // 5
    assert outcomes.count("accepted") > CORPUS // 10


def _variant(tmp_path: Path, name: str, old: str, new: str) -> Path:
    text = examples.path(name).read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / f"{name}.toml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


_HUB = "inertia_kg_m2 = [200.0, 272.0, 328.0]"
_FIXED = ('name = "f"\n[orbit]\naltitude_km = 700.0\n[[body]]\nmass_kg = 100.0\n'
          'inertia_kg_m2 = [10.0, 20.0, 25.0]\nl_m = [1.0, 0.0, 0.0]\n[[body]]\nmass_kg = 10.0\n'
          'inertia_kg_m2 = [1.0, 2.0, 2.5]\nc_m = [1.0, 0.0, 0.0]\n[[hinge]]\n{hinge}\n'
          '[initial]\n{initial}\n')


@pytest.mark.parametrize(("old", "new", "field"), [
    ("altitude_km = 700.0", "rate_rad_s = 1e-300\neccentricity = 0.5", "orbit.rate_rad_s"),
    ("altitude_km = 700.0", "period_s = 1e308\neccentricity = 0.5", "orbit.period_s"),
    ("altitude_km = 700.0", "altitude_km = 700.0\neccentricity = 1" + "0" * 400,
     "orbit.eccentricity"),
    ("altitude_km = 700.0", "altitude_km = 700.0\ntrue_anomaly_deg = 1" + "0" * 400,
     "orbit.true_anomaly_deg"),
    ("attitude_deg = [2.0, 1.0, 0.5]", "attitude_deg = [2.0, 1" + "0" * 400 + ", 0.5]",
     "initial.attitude_deg[1]"),
    ("[[3.0, -2.0, 1.0], [2.0, -2.0]]", "[[3.0, -2.0], [2.0, -2.0]]",
     "(one per coordinate of a spherical hinge)"),
])
def test_reported_3d_cases_name_their_field(tmp_path, old, new, field):
    path = _variant(tmp_path, "boom_gimbal", old, new)
    with pytest.raises(ModelError) as info:
        chainsat.load(path)
    assert field in str(info.value) and "malformed" not in str(info.value), str(info.value)


@pytest.mark.parametrize(("hinge", "initial", "field"), [
    ('kind = "fixed"', "phi_deg = [5.0, 5.0]", "initial.phi_deg[1] = 5.0"),
    ('kind = "fixed"', "dphi_dtheta = [0.0, 1.0]", "initial.dphi_dtheta[1] = 1.0"),
    ("axis = [1.0, 0.0, 0.0]", "phi_rad = [0.0, 0.1]", "initial.phi_rad[1] = 0.1"),
])
def test_planar_angles_a_hinge_cannot_make_are_refused_at_load(tmp_path, hinge, initial,
                                                                field):
    path = tmp_path / "m.toml"
    path.write_text(_FIXED.format(hinge=hinge, initial=initial), encoding="utf-8")
    with pytest.raises(ModelError, match=r"hinge\[0\]") as info:
        chainsat.load(path)
    assert field in str(info.value)
    # a universal gimbal whose first axis is t3 makes the same angle: accepted
    path.write_text(_FIXED.format(hinge='kind = "universal"\naxes = [[0.0, 0.0, 1.0], '
                                        "[0.0, 1.0, 0.0]]", initial=initial), encoding="utf-8")
    if "phi" in initial:
        chainsat.load(path)


def test_inertias_beyond_double_precision_name_the_body(tmp_path):
    # I22 = 2**63 - 1 is below the 1e24 kg m^2 limit, but against the boom's 0.05 kg m^2 the
    # mass matrix has a condition number near 1e19: no digit of its inverse is left
    path = _variant(tmp_path, "boom_gimbal", _HUB, "inertia_kg_m2 = [200.0, "
                    "9223372036854775807, 328.0]")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = chainsat.load(path)
        with pytest.raises(ModelError, match=r"body\[0\]\.inertia_kg_m2 \(hub\).*singular"):
            chainsat.linearize(sc, warn=False)


@pytest.mark.parametrize(("argv", "words"), [
    (["maneuver", "boom_gimbal", "--to", "hub.roll_deg=1e400", "--duration", "0.1orbit"],
     ["--to.hub.roll_deg", "finite angle"]),
    (["maneuver", "boom_gimbal", "--to", "hub.roll=10deg", "--duration", "1e308s"],
     ["--duration", "at most 1000 orbits"]),
    (["estimate", "boom_gimbal", "--slew", "hub.roll_deg=10", "--duration", "1e308s"],
     ["--duration", "at most 1000 orbits"]),
    (["estimate", "table1", "--slew", "phi0=1deg", "--duration", "0.1orbit", "--intervals",
      "100000000"], ["--intervals", "at most 10000"]),
    (["maneuver", "table1", "--to", "phi0=1deg", "--duration", "inf s"],
     ["--duration", "must be"]),
    (["maneuver", "table1", "--to", "phi0=1deg", "--duration", "1s", "--loss-coefficient",
      "nan"], ["--loss-coefficient", "finite"]),
    (["sweep", "table1", "--analysis", "response", "--orbits", "1e308", "--grid",
      "B1.mass_kg=1:2:2", "--out", "{tmp}/s.nc"], ["--orbits", "at most"]),
    (["sweep", "table1", "--grid", "B1.mass_kg=1:2:100000000", "--out", "{tmp}/s.nc"],
     ["--grid", "at most 10000000"]),
    (["sweep", "table1", "--grid", "B1.mass_kg=1:2:10000", "--grid", "B2.mass_kg=1:2:10000",
      "--out", "{tmp}/s.nc"], ["grid", "100000000 grid points"]),
    (["sweep", "table1", "--vary", "B1.mass_kg=normal(30,3)", "--samples", "100000000",
      "--out", "{tmp}/s.nc"], ["--samples", "at most"]),
    (["view", "table1", "-o", "{tmp}/v.html", "--simulate", "1e308"], ["--simulate", "at most"]),
    (["example", "x" * 10000], ["no bundled example", "10000 characters"]),
])
def test_flag_extremes_are_one_line_errors(tmp_path, capsys, argv, words):
    from chainsat.cli import main

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        code = main(["-q", *(a.replace("{tmp}", str(tmp_path)) for a in argv)])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and len(lines[0]) < 1000, err
    assert all(w in lines[0] for w in words), err


def test_every_angle_round_trips_exactly():
    # about 9 % of doubles in radians have no decimal in degrees that converts back to them:
    # those are written in radians, the others as the shortest decimal in degrees
    import dataclasses
    import math

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = chainsat.load(examples.path("eccentric_resonance"))
    rng = random.Random(7)
    for k in range(400):
        angles = ([rng.uniform(-7.0, 7.0) for _ in range(4)] if k % 2 else
                  [math.radians(round(rng.uniform(-360.0, 360.0), 2)) for _ in range(4)])
        angles[1] = abs(angles[1]) % math.pi  # inclination in [0, pi]
        orbit = dataclasses.replace(sc.orbit, true_anomaly=angles[0], inclination=angles[1],
                                    raan=angles[2], arg_perigee=angles[3])
        craft = sc.with_orbit(orbit)
        back = model_file.loads(model_file.dumps(craft))
        assert model_file.to_dict(back) == model_file.to_dict(craft)
        assert (back.orbit.true_anomaly, back.orbit.inclination, back.orbit.raan,
                back.orbit.arg_perigee) == tuple(angles)
    text = model_file.dumps(sc.with_orbit(dataclasses.replace(
        sc.orbit, true_anomaly=math.radians(-42.29))))
    assert "true_anomaly_deg = -42.29\n" in text


_FLAG_EDGES = ["1e308", "-1e308", "1e400", "-1", "0", "nan", "inf", "-inf", "1" + "0" * 400,
               "5e-324", "100000000", "0x10", "1,2", "", "1e6", "9223372036854775808"]


def test_every_numeric_flag_of_every_command_is_range_checked_when_read():
    # each typed flag, each edge value: refused in one line naming the flag (exit 2), or read
    # as a finite number inside the flag's own range; nothing is computed here
    import argparse
    import math

    from chainsat.cli import _Parser, build_parser
    from chainsat.commands import _types

    typed = {getattr(_types, name) for name in dir(_types) if callable(getattr(_types, name))}
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    checked = 0
    for command, cp in sub.choices.items():
        for action in cp._actions:
            if action.type not in typed or not action.option_strings:
                continue
            flag = max(action.option_strings, key=len)
            for value in _FLAG_EDGES:
                try:
                    got = _Parser._get_value(cp, action, value)
                except ModelError as err:
                    assert flag in str(err) and "\n" not in str(err), (command, flag, err)
                    continue
                except argparse.ArgumentError:
                    continue  # argparse's own one-line usage error (exit 2)
                checked += 1
                if isinstance(got, float | int):
                    assert math.isfinite(got) and abs(got) <= 2**63, (command, flag, value)
    assert checked > 20  # the edge values that are valid somewhere were read, not refused

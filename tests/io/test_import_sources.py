"""``chainsat import`` refuses, before reading the source, names that the model file could not
hold (line breaks, escape sequences, overlong), in one line naming ``--name``."""

from __future__ import annotations

import warnings

import pytest

from chainsat.cli import main


@pytest.mark.parametrize("name", ["a\nb", "a\x1b[31mb", "x" * 500])
def test_names_the_model_file_could_not_hold_are_refused(tmp_path, capsys, name):
    (tmp_path / "r.urdf").write_text('<robot name="r"><link name="a"/></robot>')
    out = tmp_path / "m.toml"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        code = main(["import", str(tmp_path / "r.urdf"), "--orbit", "altitude_km=500", "-o",
                     str(out), "--name", name])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--name" in err, err
    assert len(err) < 400 and not out.exists()

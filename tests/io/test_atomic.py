"""Output files are whole or absent, with ordinary permissions."""

from __future__ import annotations

import os
import stat

import pytest

from chainsat.io.atomic import atomic_write, atomic_write_bytes


def test_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "out.nc"

    def write(tmp: str) -> None:
        with open(tmp, "w") as fh:
            fh.write("half")
        raise OSError("disk full")

    with pytest.raises(OSError):
        atomic_write(target, write)
    assert list(tmp_path.iterdir()) == []


def test_failed_write_keeps_the_previous_file(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("old")

    def write(tmp: str) -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, write)
    assert target.read_text() == "old" and len(list(tmp_path.iterdir())) == 1


def test_permissions_follow_the_umask_like_open(tmp_path):
    old = os.umask(0o022)
    try:
        atomic_write_bytes(tmp_path / "a.bin", b"x")
        (tmp_path / "b.bin").write_bytes(b"x")
    finally:
        os.umask(old)
    mode_a = stat.S_IMODE((tmp_path / "a.bin").stat().st_mode)
    mode_b = stat.S_IMODE((tmp_path / "b.bin").stat().st_mode)
    assert mode_a == mode_b == 0o644

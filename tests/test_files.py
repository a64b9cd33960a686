"""Atomic writes: the output appears whole or not at all, with ordinary permissions."""

import os
import stat

import pytest

from fairspline.errors import InvalidInputError
from fairspline.io import atomic_write, atomic_write_with


def test_atomic_write_gives_umask_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        path = atomic_write(tmp_path / "a.txt", "hello")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o644
    assert path.read_text() == "hello"


def test_failed_writer_leaves_nothing(tmp_path):
    def broken(tmp):
        with open(tmp, "w") as fh:
            fh.write("partial")
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError):
        atomic_write_with(tmp_path / "b.txt", broken)
    assert list(tmp_path.iterdir()) == []


def test_no_overwrite_without_force(tmp_path):
    target = tmp_path / "c.txt"
    target.write_text("old")
    with pytest.raises(InvalidInputError, match="must not exist already"):
        atomic_write(target, "new")
    assert target.read_text() == "old"
    atomic_write(target, "new", force=True)
    assert target.read_text() == "new"

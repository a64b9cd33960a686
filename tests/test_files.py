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


def test_a_device_is_written_in_place_never_replaced(tmp_path):
    # /dev/null stays a character device however often we write "into" it (as root a rename over
    # it would have replaced the node with a plain file)
    import os as _os

    atomic_write("/dev/null", "discarded")
    atomic_write_with("/dev/null", lambda tmp: open(tmp, "w").write("also discarded"), force=True)
    assert stat.S_ISCHR(_os.stat("/dev/null").st_mode)
    fifo = tmp_path / "pipe"
    _os.mkfifo(fifo)
    import threading

    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo).read()))
    reader.start()
    atomic_write(fifo, "through the pipe")
    reader.join(5)
    assert got == ["through the pipe"]
    assert stat.S_ISFIFO(_os.stat(fifo).st_mode)


def test_a_write_sweeps_stale_temporaries_of_any_file_in_its_folder(tmp_path):
    import subprocess
    import sys

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = [tmp_path / f".a.dxf.fairspline-{dead.pid}-lzpn4qag.dxf", tmp_path / f".noext.fairspline-{dead.pid}-x_1.tmp"]
    live = tmp_path / f".a.dxf.fairspline-{os.getpid()}-abc.dxf"
    mine = [tmp_path / ".a.dxf.fairspline-notapid-abc.dxf", tmp_path / f"a.dxf.fairspline-{dead.pid}-abc.dxf"]
    for p in [*stale, live, *mine]:
        p.write_text("x")
    atomic_write(tmp_path / "b.txt", "hello")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in [live, *mine, tmp_path / "b.txt"])

"""Every output goes through ucc.atomic: the user's umask, a symlink written through, a
device or FIFO refused, the file and its folder fsynced, no temporary file left."""
from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest
from click.testing import CliRunner

from ucc import atomic
from ucc.cli import main

SRC = "neuron cell\nin drive\nout spike\nstate v = 0\nv = v + drive\nsend(spike, v)\n"


def invoke(*args):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


@pytest.fixture
def umask022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def test_new_and_compile_get_the_umask_and_keep_a_mode(tmp_path, umask022, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert invoke("new", "cell").exit_code == 0
    assert stat.S_IMODE(os.stat("cell.uc").st_mode) == 0o644
    assert invoke("compile", "cell.uc", "-o", "cell.ucx").exit_code == 0
    assert stat.S_IMODE(os.stat("cell.ucx").st_mode) == 0o644
    os.chmod("cell.ucx", 0o600)
    assert invoke("compile", "cell.uc", "-o", "cell.ucx").exit_code == 0
    assert stat.S_IMODE(os.stat("cell.ucx").st_mode) == 0o600


def test_a_symlink_is_written_through(tmp_path):
    (tmp_path / "c.uc").write_text(SRC)
    target = tmp_path / "real.ucx"
    target.write_text("old")
    link = tmp_path / "link.ucx"
    link.symlink_to(target)
    r = invoke("compile", str(tmp_path / "c.uc"), "-o", str(link))
    assert r.exit_code == 0, r.output
    assert link.is_symlink() and target.read_text().startswith("{")


def _special_files(tmp_path: Path):
    fifo = tmp_path / "fifo.ucx"
    os.mkfifo(fifo)
    yield fifo
    dev = tmp_path / "null.ucx"
    try:
        os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))    # a /dev/null of our own
    except PermissionError:
        return
    yield dev


def test_devices_and_fifos_are_refused_as_outputs(tmp_path):
    (tmp_path / "c.uc").write_text(SRC)
    for special in _special_files(tmp_path):
        before = os.stat(special).st_mode
        r = invoke("compile", str(tmp_path / "c.uc"), "-o", str(special))
        assert r.exit_code == 1 and "E0911" in r.output and "regular file" in r.output
        assert os.stat(special).st_mode == before              # still the special file
        with pytest.raises(OSError, match="regular file"):
            atomic.write_atomic(special, "x")
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


def test_the_file_and_its_folder_are_fsynced_and_nothing_is_left_on_error(tmp_path,
                                                                         monkeypatch):
    synced = []
    real = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(stat.S_ISDIR(
        os.fstat(fd).st_mode)), real(fd)))
    atomic.write_atomic(tmp_path / "a.txt", "hello")
    assert synced == [False, True]                  # the file, then its folder
    with pytest.raises(RuntimeError):
        with atomic.atomic_writer(tmp_path / "b.txt") as f:
            f.write(b"half")
            raise RuntimeError("interrupted")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]

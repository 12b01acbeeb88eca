"""ucc.atomic: a write replaces the file whole, with the permissions an ordinary write
would give it."""
from __future__ import annotations

import os

import pytest

from ucc.atomic import atomic_writer, write_atomic


def test_a_new_file_gets_the_umask_mode_and_an_old_one_keeps_its_mode(tmp_path):
    umask = os.umask(0o027)
    try:
        write_atomic(tmp_path / "new.txt", "x")
        assert (tmp_path / "new.txt").stat().st_mode & 0o777 == 0o640
    finally:
        os.umask(umask)
    old = tmp_path / "old.txt"
    old.write_text("before")
    old.chmod(0o604)
    write_atomic(old, b"after")
    assert old.read_bytes() == b"after" and old.stat().st_mode & 0o777 == 0o604


def test_an_exception_leaves_the_old_file_and_no_temporary(tmp_path):
    f = tmp_path / "data.bin"
    f.write_bytes(b"old")
    with pytest.raises(RuntimeError), atomic_writer(f) as out:
        out.write(b"half")
        raise RuntimeError("stop")
    assert f.read_bytes() == b"old" and os.listdir(tmp_path) == ["data.bin"]

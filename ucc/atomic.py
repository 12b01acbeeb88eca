"""Atomic file writes: nothing a user made is lost to a crash half-way through a write.

The data goes to a temporary file in the destination's folder, is flushed to disk
(``fsync``), and then replaces the destination in one ``os.replace``, after which the
folder is fsynced too, so the new name survives a power cut.  The file gets the
permissions an ordinary write would give it: an existing destination's mode, else
``0o666`` less the umask (a temporary file alone would be private, ``0o600``).  A
symbolic link is written through (its target is replaced; the link stays), and a
destination that exists but is not a regular file (a device such as /dev/null, a FIFO,
a folder) is refused with an ``OSError`` before anything is written: an atomic replace
would put a regular file in its place.
"""
from __future__ import annotations

import contextlib
import errno
import json
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any


def _mode(path: Path) -> int:
    try:
        return stat.S_IMODE(path.stat().st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def destination(path: str | os.PathLike) -> Path:
    """The file a write to ``path`` replaces: a symlink's target; an OSError when it
    exists and is not a regular file."""
    path = Path(os.path.realpath(path)) if os.path.islink(path) else Path(path)
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        return path
    except OSError:
        return path                 # the write itself will say what is wrong
    if not stat.S_ISREG(mode):
        kind = ("a folder" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode) else
                "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else
                "not a regular file")
        raise OSError(errno.EINVAL, f"{kind}: an output must be a regular file (write to "
                                    f"stdout with -o - where the command offers it)",
                      str(path))
    return path


def _sync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass                        # some file systems cannot sync a folder
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_writer(path: str | os.PathLike) -> Iterator[IO[bytes]]:
    """A binary file whose content replaces ``path`` when the ``with`` block ends
    without an exception (and is discarded if it raises)."""
    path = destination(path)
    folder = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=str(folder))
    try:
        with os.fdopen(fd, "wb") as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, _mode(path))
        os.replace(tmp, path)
        _sync_folder(folder)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_atomic(path: str | os.PathLike, text: str | bytes) -> None:
    """Write ``text`` (UTF-8) or ``bytes`` to ``path`` atomically (temporary file + rename)."""
    with atomic_writer(path) as f:
        f.write(text if isinstance(text, bytes) else text.encode("utf-8"))


def write_json_atomic(path: str | os.PathLike, obj: Any) -> None:
    """Write ``obj`` as indented JSON to ``path`` atomically."""
    write_atomic(path, json.dumps(obj, indent=1) + "\n")

"""Atomic file writes: nothing a user made is lost to a crash half-way through a write.

The data goes to a temporary file in the destination's folder, which then replaces the
destination in one ``os.replace``.  The file gets the permissions an ordinary write
would give it: an existing destination's mode, else ``0o666`` less the umask (a
temporary file alone would be private, ``0o600``).
"""
from __future__ import annotations

import contextlib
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


@contextlib.contextmanager
def atomic_writer(path: str | os.PathLike) -> Iterator[IO[bytes]]:
    """A binary file whose content replaces ``path`` when the ``with`` block ends
    without an exception (and is discarded if it raises)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=str(path.parent or "."))
    try:
        with os.fdopen(fd, "wb") as f:
            yield f
        os.chmod(tmp, _mode(path))
        os.replace(tmp, path)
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

"""Reading an input file like every other tool: only a regular file, never blocking on
a FIFO, never reading an endless device to its end.

``open_regular`` opens with ``O_NONBLOCK`` (so a FIFO cannot hang the open) and checks
the opened file itself with ``fstat`` (no window between a check and the open); a
folder raises ``IsADirectoryError``, any other non-regular file an ``OSError`` with
``EINVAL``.  ``read_regular`` reads at most ``cap`` bytes and raises ``FileTooLarge``
beyond them, so /dev/zero or a huge file costs at most ``cap`` + 1 bytes of memory.
"""
from __future__ import annotations

import errno
import os
import stat
from typing import IO


MAX_SOURCE_BYTES = 262_144     # a .uc source: 256 KiB, far beyond any neuron program


class FileTooLarge(OSError):
    """An input larger than its cap."""


def open_regular(path: str | os.PathLike) -> IO[bytes]:
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    try:
        mode = os.fstat(fd).st_mode
        if stat.S_ISDIR(mode):
            raise IsADirectoryError(errno.EISDIR, "is a folder, not a file", str(path))
        if not stat.S_ISREG(mode):
            kind = ("a FIFO" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode)
                    else "a device")
            raise OSError(errno.EINVAL, f"{kind}, not a regular file", str(path))
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_regular(path: str | os.PathLike, cap: int) -> bytes:
    """The bytes of the regular file ``path``; FileTooLarge when it has more than ``cap``."""
    with open_regular(path) as f:
        data = f.read(cap + 1)
    if len(data) > cap:
        raise FileTooLarge(errno.EFBIG, f"larger than {cap:,} bytes", str(path))
    return data

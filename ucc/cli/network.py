"""The network a command argument names (``ucc run``, ``map``, ``lint``)."""
from __future__ import annotations

from typing import TYPE_CHECKING

from . import STDIN, input_name, read_source
from .kinds import expect_kind

if TYPE_CHECKING:                                     # pragma: no cover
    from ..profile import Profile


def load_net(path: str, command: str, stdin_filename: str | None = None,
             profile: Profile | None = None, include_dirs=()):
    """The network a command argument names (``ucc run``, ``map``, ``lint``): a file,
    ``-`` (stdin: its programs' paths resolve from ``stdin_filename``'s folder, default
    the working directory) or a built-in network (ucc.builtin); checked to be a
    network file (E0916)."""
    from vm.loader import load_network, loads_network

    from ..builtin import resolve
    if path == STDIN:
        expect_kind(path, command, ("network",), stdin_filename)
        text = read_source(path, stdin_filename)
        return loads_network(text, input_name(path, stdin_filename), profile, include_dirs)
    path = resolve(path)
    expect_kind(path, command, ("network",))
    return load_network(path, profile, include_dirs)

"""What kind of file a path holds, so that a command given the wrong kind says so in one
line (E0916) instead of failing to parse it.

    file_kind(path) -> "source" | "object" | "network" | "policy" | "profile" | None
    expect_kind(path, command, accepts)      raises UserError E0916 for another kind

The content decides where it is conclusive (a JSON object with ``"format": "ucx/1"`` is
an object whatever its name), then the extension, then a look at the text for a file
without a known extension.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

from . import fail

# how a kind is named in a message
KINDS = {
    "source": "a .uc source",
    "object": "a ucc object (.ucx: compiled microcode)",
    "network": "a network file (YAML)",
    "policy": "a ucc-policy/1 file (a Q-table)",
    "profile": "a chip profile (TOML)",
}
# the command that takes each kind
COMMAND_FOR = {"source": "compile", "object": "disasm", "network": "run", "policy": "eval"}

EXTENSIONS = {".uc": "source", ".ucx": "object", ".yaml": "network", ".yml": "network",
              ".toml": "profile", ".json": "policy"}
SNIFF_BYTES = 64 << 10

_JSON_FORMAT = re.compile(r'"format"\s*:\s*"(ucx|ucc-policy)/')
_NETWORK = re.compile(r"^populations\s*:", re.M)
_PROFILE = re.compile(r"^\[(public|assumed)\]\s*$", re.M)
_SOURCE = re.compile(r"^[ \t]*(neuron|state|param|const|in|out|include|inline[ \t]+fn)"
                     r"[ \t]", re.M)


def file_kind(path: str | os.PathLike) -> str | None:
    """The kind of the file at ``path`` (one of :data:`KINDS`), or None when it is
    missing, unreadable, not a regular file or none of these."""
    p = Path(path)
    try:
        if not p.is_file():
            return None
        with open(p, "rb") as f:
            head = f.read(SNIFF_BYTES)
    except (OSError, ValueError):
        return None
    return text_kind(str(p), head.decode("utf-8", "replace"))


def text_kind(name: str, text: str) -> str | None:
    """The kind of a file named ``name`` holding ``text`` (its first bytes will do; a
    name without a known extension, as ``<stdin>``, leaves it to the text)."""
    text = text[:SNIFF_BYTES].lstrip("\ufeff")
    if text.lstrip().startswith("{"):
        m = _JSON_FORMAT.search(text)
        if m:
            return "object" if m.group(1) == "ucx" else "policy"
    kind = EXTENSIONS.get(Path(name).suffix.lower())
    if kind is not None:
        return kind
    if _NETWORK.search(text):
        return "network"
    if _PROFILE.search(text):
        return "profile"
    if _SOURCE.search(text):
        return "source"
    return None


def wrong_kind(path: str, command: str, accepts: tuple[str, ...],
               kind: str | None = None) -> str | None:
    """The one-line message for giving ``command`` the file ``path`` (of ``kind``, by
    default the file's) when it takes the kinds ``accepts``; None when the file is of
    such a kind (or of no known kind)."""
    kind = kind or file_kind(path)
    if kind is None or kind in accepts:
        return None
    takes = " or ".join(KINDS[k] for k in accepts)
    msg = f"{path} is {KINDS[kind]}; `ucc {command}` takes {takes}"
    if kind == "profile":
        return msg + f" — pass it with --chip {path}"
    other = COMMAND_FOR.get(kind)
    if other is None or other == command:
        return msg
    if kind in ("source", "object") and "network" in accepts:
        net = f"name it in a network file (a population's 'program: {Path(path).name}')"
        return f"{msg} — " + (f"compile it with 'ucc compile {path}', or {net}"
                              if kind == "source" else net)
    return f"{msg} — did you mean 'ucc {other} {path}'?"


def expect_kind(path: str, command: str, accepts: tuple[str, ...],
                stdin_filename: str | None = None) -> None:
    """Raise E0916 when the file ``path`` is of a kind ``command`` does not take; for
    ``-``, the kind of what stdin holds, under the name ``stdin_filename``."""
    if path == "-":
        from . import input_name, read_stdin
        path = input_name(path, stdin_filename)
        kind = text_kind(path, read_stdin()[:SNIFF_BYTES].decode("utf-8", "replace"))
        msg = wrong_kind(path, command, accepts, kind) if kind else None
    else:
        msg = wrong_kind(path, command, accepts)
    if msg is not None:
        raise fail("E0916", msg)

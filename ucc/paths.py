"""Where ucc keeps its caches, how a folder of ucc's is shown, and the spelling of "off"
for its switches.

Imports nothing beyond ``os``: the ``ucc`` command's start-up (:mod:`ucc.boot`) uses it
before anything else is imported, and so do the caches (:mod:`ucc.cache`, the VM's build
cache)."""
from __future__ import annotations

import os

OFF = ("0", "off", "no", "false")


def cache_root() -> str:
    """The root of every cache of ucc: ``$UCC_CACHE``, else ``$XDG_CACHE_HOME/ucc``, else
    ``~/.cache/ucc`` (the XDG base directory default)."""
    return os.environ.get("UCC_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
        "ucc")


def shown(path: str) -> str:
    """``path`` relative to the working directory when it lies below it (in a checkout,
    diagnostics and listings read ``ucc/stdlib/fixed.uc``, ``programs/qlearn.yaml``), else
    absolute."""
    d = os.path.abspath(path)
    try:
        here = os.getcwd()
        if os.path.commonpath([d, here]) == here:
            return os.path.relpath(d, here)
    except (OSError, ValueError):
        pass
    return d

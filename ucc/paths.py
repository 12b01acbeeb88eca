"""Where ucc keeps its caches, and the spelling of "off" for its switches.

Imports nothing beyond ``os``: the ``ucc`` command's start-up (:mod:`ucc.boot`) uses it
before anything else is imported, and so do the caches (:mod:`ucc.cache`, the VM's build
cache)."""
from __future__ import annotations

import os

OFF = ("0", "off", "no", "false")


def cache_root() -> str:
    """``$UCC_CACHE``, default ``~/.cache/ucc`` (the root of every cache of ucc)."""
    return os.environ.get("UCC_CACHE") or os.path.join(os.path.expanduser("~"), ".cache",
                                                       "ucc")

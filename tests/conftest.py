"""Shared pytest options: ``--update-golden`` rewrites golden CLI outputs.

The session's start-up cache (``UCC_LOAD_CACHE``, ucc/cache.py) is a temporary directory."""
from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent / "cli"))


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true", default=False,
                     help="rewrite tests/golden/* from the current outputs")


def pytest_configure(config):
    # the start-up cache (ucc/cache.py) of this session's many temporary programs goes to
    # a temporary directory, not to the user's ~/.cache/ucc/load (the tests still use it)
    if "UCC_LOAD_CACHE" not in os.environ:
        config._ucc_load_cache = tempfile.mkdtemp(prefix="ucc-load-cache-")
        os.environ["UCC_LOAD_CACHE"] = config._ucc_load_cache


def pytest_unconfigure(config):
    d = getattr(config, "_ucc_load_cache", None)
    if d is not None:
        os.environ.pop("UCC_LOAD_CACHE", None)
        shutil.rmtree(d, ignore_errors=True)

"""The suite's shared fixtures and options (tests/README.md).

* ``engine``: every engine of the VM's registry (``vm.engines.ENGINES``), one test each;
  an engine that needs a C or C++ compiler (``vm.engines.NEEDS_COMPILER``) is skipped,
  with the reason, where none works.
* ``--update-golden`` rewrites the outputs of the golden transcripts (tests/golden/).

The session's start-up cache (``UCC_LOAD_CACHE``, ucc/cache.py) is a temporary directory."""
from __future__ import annotations

import os
import shutil
import tempfile

import pytest

from tests.support import engines


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true", default=False,
                     help="rewrite the outputs of tests/golden/*.txt (each file keeps "
                          "its command line)")


@pytest.fixture(params=engines.NAMES)
def engine(request) -> str:
    """An engine's name: the test runs once on every engine of vm.engines.ENGINES."""
    name = request.param
    why = engines.unavailable(name)
    if why is not None:
        pytest.skip(f"engine {name!r} needs a C/C++ compiler, and none works here: {why}")
    return name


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

"""Start-up of the ``ucc`` command: ucc's bytecode kept in its own cache directory.

Python compiles every imported module's source to bytecode and normally keeps it in a
``__pycache__`` folder beside the source.  With ``PYTHONDONTWRITEBYTECODE`` set (as on
machines whose source trees must stay clean) nothing is kept, and every ``ucc`` command
compiles ucc's own ~300 kB of source again: about 85 ms of each start-up.  In that case
the command keeps the bytecode under ``$UCC_CACHE/pyc`` instead (default
``~/.cache/ucc/pyc``, beside the compiled engine's libraries), through Python's own
``sys.pycache_prefix``: the source tree stays untouched, and Python checks each file's
bytecode against its source as usual.  ``UCC_PYCACHE=off`` (or ``0``, ``no``,
``false``) honours ``PYTHONDONTWRITEBYTECODE`` fully.  Only the command does this;
importing ``ucc`` as a library changes nothing.

Kept free of imports beyond ``os``, ``sys`` and :mod:`ucc.paths`: it runs before everything else.
"""
from __future__ import annotations

import os
import sys

from .paths import OFF, cache_root


def bytecode_cache() -> None:
    """Keep bytecode under ``$UCC_CACHE/pyc`` when Python would otherwise keep none."""
    if not sys.dont_write_bytecode or sys.pycache_prefix is not None:
        return                       # bytecode is kept already (beside the source, or
                                     # under the user's own PYTHONPYCACHEPREFIX)
    if os.environ.get("UCC_PYCACHE", "").strip().lower() in OFF:
        return
    sys.pycache_prefix = os.path.join(cache_root(), "pyc")
    sys.dont_write_bytecode = False


def main():
    """The ``ucc`` console script."""
    bytecode_cache()
    from .cli import main as cli_main
    return cli_main()

"""One line on stderr before a step that will take seconds (a large network file, a C
build), so that no command waits in silence.  Library use is silent: the command line
turns it on (:func:`enable`, ``ucc.cli.main``); :func:`say` is then a ``ucc: ...`` line."""
from __future__ import annotations

import sys

_enabled = False


def enable(on: bool = True) -> None:
    global _enabled
    _enabled = on


def say(text: str) -> None:
    if _enabled:
        try:
            print(f"ucc: {text}", file=sys.stderr, flush=True)
        except (OSError, ValueError):          # stderr closed: nothing to tell
            pass

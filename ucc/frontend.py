"""The .uc front end: source -> :class:`~ucc.ir.LoweredProgram` -> object.

    lower_file(path, profile, source=None) -> LoweredProgram    (raises DiagnosticError)
    compile_file(path, profile, source=None) -> Object          (lower_file + assemble)

``source`` lets callers pass the text instead of reading ``path`` (includes are still
resolved relative to ``path``).  Every source text is registered with
``ucc.diag.SOURCES`` so diagnostics and listings can show lines.
"""
from __future__ import annotations

import sys

from .backend.assemble import assemble
from .backend.objfile import Object
from .diag import Diagnostic, DiagnosticError
from .ir import LoweredProgram
from .profile import Profile

_DEPTH = 20000


def lower_file(path: str, profile: Profile, source: str | None = None) -> LoweredProgram:
    from .lower.program import Lowerer
    old = sys.getrecursionlimit()
    if old < _DEPTH:
        sys.setrecursionlimit(_DEPTH)
    try:
        return Lowerer(profile).run(str(path), source)
    except DiagnosticError:
        raise
    except RecursionError:
        raise DiagnosticError(Diagnostic("error", "E0103", "program nested too deeply to "
                                         "compile", None)) from None
    except Exception as e:   # a bug in ucc, never the user's fault: no traceback
        raise DiagnosticError(Diagnostic(
            "error", "E0001", f"internal compiler error: {type(e).__name__}: {e}", None,
            ["please report this with the source file"])) from e
    finally:
        if old < _DEPTH:
            sys.setrecursionlimit(old)


def compile_file(path: str, profile: Profile, source: str | None = None) -> Object:
    return assemble(lower_file(path, profile, source), profile)

"""ucc lint: instruction-level warnings over a lowered program or an object.

One check per module; each module has ``CODES`` (stable code -> summary: the codes the
registry :mod:`ucc.codes` lists for that module, documented in ``docs/diagnostics.md``)
and ``check(unit)`` yielding warnings.  Because the checks
run on instructions, they apply equally to raw and structured code.

A warning is silenced by a comment ``// lint: allow W0401`` (codes separated by
commas or spaces) on the source line it points at.
"""
from __future__ import annotations

import re

from ..diag import SOURCES, Diagnostic, DiagnosticError
from ..ir import LoweredProgram
from ..profile import Profile
from . import cycles, mixing, overflow, sends, shifts, uninit, unused
from ..analysis.unit import Unit, from_object, from_program

CHECKS = (unused, uninit, shifts, overflow, mixing, cycles, sends)
CODES: dict[str, str] = {c: s for mod in CHECKS for c, s in mod.CODES.items()}

_ALLOW = re.compile(r"lint:\s*allow\s+([W0-9 ,]+)")


def _allowed(d: Diagnostic) -> bool:
    if d.span is None:
        return False
    text = SOURCES.line(d.span.file, d.span.line) or ""
    m = _ALLOW.search(text)
    return bool(m) and d.code in re.split(r"[ ,]+", m.group(1).strip())


def lint_unit(unit: Unit) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    for mod in CHECKS:
        out.extend(d for d in mod.check(unit) if not _allowed(d))
    out.sort(key=lambda d: ((d.span.file, d.span.line, d.span.col) if d.span else ("", 0, 0),
                            d.code))
    return out


def lint_program(prog: LoweredProgram, profile: Profile) -> list[Diagnostic]:
    return lint_unit(from_program(prog, profile))


def lint_object(obj, profile: Profile, where: str = "<object>") -> list[Diagnostic]:
    return lint_unit(from_object(obj, profile, where))


def lint_source(path: str, profile: Profile, source: str | None = None,
                include_dirs=()) -> list[Diagnostic]:
    """Compile a .uc source (``source``, else the file ``path``) and lint it: its
    warnings, or the errors that stop it compiling."""
    from ..backend.assemble import assemble
    from ..frontend import lower_file
    try:
        prog = lower_file(path, profile, source=source, include_dirs=include_dirs)
        assemble(prog, profile)
    except DiagnosticError as e:
        return e.diagnostics
    return lint_program(prog, profile)


__all__ = ["CHECKS", "CODES", "lint_program", "lint_object", "lint_source", "lint_unit",
           "Unit"]

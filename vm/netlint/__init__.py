"""``ucc lint NET.yaml``: network-level warnings (W16xx) over a loaded network.

The instruction-level linter (:mod:`ucc.lint`) sees one program; these checks see how
programs are wired: which traces a rule reads and who sets them, how large the drive
into a port can get, which ports and populations nothing connects, which probes record
nothing.  One check per module, each with ``CODES`` (its codes of the registry
:mod:`ucc.codes`, documented in ``docs/diagnostics.md`` and ``docs/netlint.md``) and
``check(ctx)`` yielding warnings over a :class:`~vm.netlint.context.Context`, whose
per-population facts come from the network's fixpoint of the interval analysis
(:mod:`vm.netlint.flow`).

It lives in ``vm`` because it reads the VM's loaded network (vm.spec, vm.loader); the
compiler half (ucc.lint) never imports ``vm`` (docs/architecture.md).

A warning is silenced by a comment ``# lint: allow W1605: reason`` (codes separated by
commas or spaces; what follows them is the reason) on the line it points at: the YAML
line, or the ``.uc`` line (``// lint: allow W1604: reason``) for a warning about a
program's instruction.
"""
from __future__ import annotations

import re

from ucc.diag import SOURCES, Diagnostic

from ..spec import Network
from . import chip, clips, drive, ports, probes, traces
from .context import Context, Where

CHECKS = (traces, drive, clips, ports, probes, chip)
CODES: dict[str, str] = {c: s for mod in CHECKS for c, s in mod.CODES.items()}

ALLOW = re.compile(r"lint:\s*allow\s+([W0-9 ,]+)")


def allowed(d: Diagnostic) -> bool:
    """Whether the line a warning points at carries ``lint: allow`` with its code."""
    if d.span is None:
        return False
    m = ALLOW.search(SOURCES.line(d.span.file, d.span.line) or "")
    return bool(m) and d.code in re.split(r"[ ,]+", m.group(1).strip())


def lint_network(net: Network, text: str | None = None) -> list[Diagnostic]:
    """Every check's warnings over ``net``, the allowed ones left out, in file order
    (``text``: the network's YAML when it was not read from ``net.file``)."""
    ctx = Context(net, Where(net, text))
    out = [d for mod in CHECKS for d in mod.check(ctx) if not allowed(d)]
    out.sort(key=lambda d: ((d.span.file, d.span.line, d.span.col) if d.span else ("", 0, 0),
                            d.code))
    return out


__all__ = ["CHECKS", "CODES", "Context", "lint_network"]

"""Check: unreachable code in the lowered body (E0701).

One forward pass (branches only go forward): an instruction is reachable if the one
before it falls through, or a reachable branch targets a label in front of it.  The first
unreachable instruction after each `end` / `jmp` is reported.
"""
from __future__ import annotations

from ..diag import Diagnostic
from ..ir import Label, MInstr
from ..isa.table import BY_NAME
from .codes import diag


def check_reachability(body: list, where=lambda mi: mi.span) -> list[Diagnostic]:
    """``where(instr)`` gives the span to report (the statement an instruction came
    from)."""
    out: list[Diagnostic] = []
    reachable = True
    targeted: set[str] = set()
    after: MInstr | None = None
    reported = False
    for item in body:
        if isinstance(item, Label):
            if item.name in targeted:
                reachable = True
            continue
        if not reachable:
            if not reported:
                note = f"'{after.mnemonic}' at {after.span}" if after and after.span else ""
                out.append(diag("E0701", f"unreachable code after '{after.mnemonic}'",
                                where(item), note and f"control never passes {note}",
                                "remove it, or put a label that a branch targets in front "
                                "of it"))
                reported = True
            continue
        reported = False
        ins = BY_NAME[item.mnemonic]
        for kind, v in zip(ins.operands, item.args):
            if kind == "target" and isinstance(v, str):
                targeted.add(v)
        if item.mnemonic in ("end", "jmp"):
            reachable = False
            after = item
    return out

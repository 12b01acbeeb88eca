"""The worst-case cycles of one time step: the longest path through the forward-only
CFG, with cycle costs from the ISA table."""
from __future__ import annotations

from ..isa.table import END
from .unit import Unit


def worst_case_cycles(unit: Unit) -> int:
    n = len(unit.ops)
    dist: list[int | None] = [None] * (n + 1)
    dist[0] = 0
    worst = 0
    for op in unit.ops:
        d = dist[op.addr]
        if d is None:
            continue
        d += op.ins.cycles
        if op.ins.klass == END:
            worst = max(worst, d)
        for s in op.successors(n):
            dist[s] = d if dist[s] is None else max(dist[s], d)
    if dist[n] is not None:
        worst = max(worst, dist[n])
    return worst

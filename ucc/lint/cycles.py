"""W0501: the worst-case cycles of one time step (longest path through the forward-only
CFG, cycle costs from the ISA table) exceed the profile's ``cycle_budget``."""
from __future__ import annotations

from ..isa.table import END
from .unit import Unit

CODES = {"W0501": "worst-case cycles per step exceed the profile's cycle budget"}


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


def check(unit: Unit):
    worst = worst_case_cycles(unit)
    budget = unit.profile.cycle_budget
    if worst > budget:
        yield unit.warning(
            "W0501", f"'{unit.name}' may take {worst} cycles in one time step; the "
                     f"{unit.profile.name} profile's budget is {budget}", unit.span,
            "the worst case is the longest path through the program; cycle costs are "
            "listed in docs/isa.md")

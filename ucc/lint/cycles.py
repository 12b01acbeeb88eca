"""W0501: the worst-case cycles of one time step (longest path through the forward-only
CFG, cycle costs from the ISA table) exceed the profile's ``cycle_budget``."""
from __future__ import annotations

from ..analysis.cycles import worst_case_cycles
from ..analysis.unit import Unit
from ..codes import emitted_by

CODES = emitted_by(__name__)        # W0501: summaries in ucc/codes.py


def check(unit: Unit):
    worst = worst_case_cycles(unit)
    budget = unit.profile.cycle_budget
    if worst > budget:
        yield unit.warning(
            "W0501", f"'{unit.name}' may take {worst} cycles in one time step; the "
                     f"{unit.profile.name} profile's budget is {budget}", unit.span,
            "the worst case is the longest path through the program; cycle costs are "
            "listed in docs/isa.md")

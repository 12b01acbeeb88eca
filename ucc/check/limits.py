"""Check: limits of the chip profile (E04xx) — ports, traces, program length."""
from __future__ import annotations

from ..diag import Span
from ..profile import Profile
from .codes import diag, err


def check_port_count(direction: str, count: int, span: Span, p: Profile):
    """A diagnostic when the ``count``-th port of ``direction`` exceeds the profile."""
    limit = p.input_ports if direction == "in" else p.output_ports
    if count > limit:
        code = "E0403" if direction == "in" else "E0404"
        kind = "input" if direction == "in" else "output"
        return diag(code, f"too many {kind} ports: this is number {count}; the {p.name} "
                          f"profile allows {limit}", span,
                    "combine signals into one port, or split the neuron")
    return None


def check_trace(k: int, span: Span, p: Profile) -> None:
    if not 1 <= k <= p.traces:
        raise err("E0405", f"trace y{k} does not exist: the {p.name} profile has "
                           f"y1..y{p.traces}", span)


def check_program_words(n: int, name: str, span: Span | None, p: Profile):
    if n > p.program_words:
        return diag("E0401", f"program '{name}' needs {n} words; the {p.name} profile "
                             f"allows {p.program_words}", span,
                    f"word {p.program_words} (the first that does not fit) comes from here",
                    "split the neuron into two populations, or simplify it")
    return None

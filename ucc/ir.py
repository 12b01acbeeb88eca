"""The lowered program: what the front end hands to the backend and to lint.

After parsing, checking and lowering, a neuron program is a flat list of machine
instructions (:class:`MInstr`) with resolved register/port/immediate operands and
symbolic branch targets, plus the layout of its registers and ports.  The backend
(``ucc.backend``) turns it into words and an object file; lint analyses it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .diag import Span


@dataclass
class Register:
    name: str
    index: int
    kind: str                 # "state" | "param" | "temp"
    lo: int                   # declared value range (inclusive), for lint
    hi: int
    init: int = 0             # initial value (state) or default (param)
    span: Span | None = None

    def to_dict(self) -> dict:
        return {"name": self.name, "index": self.index, "kind": self.kind,
                "lo": self.lo, "hi": self.hi, "init": self.init}


@dataclass
class Port:
    name: str
    index: int
    direction: str            # "in" | "out"
    lo: int                   # declared value range, for lint
    hi: int
    span: Span | None = None

    def to_dict(self) -> dict:
        return {"name": self.name, "index": self.index, "direction": self.direction,
                "lo": self.lo, "hi": self.hi}


@dataclass
class MInstr:
    """One machine instruction.  ``args`` follow the ISA table's operand order; a branch
    target is a label name (str) until the backend resolves it to an address."""
    mnemonic: str
    args: list
    span: Span | None = None
    flags: tuple[str, ...] = ()   # e.g. ("unrounded-shr",) for lint


@dataclass
class Label:
    name: str
    span: Span | None = None


@dataclass
class LoweredProgram:
    name: str
    path: str
    registers: list[Register] = field(default_factory=list)
    inputs: list[Port] = field(default_factory=list)
    outputs: list[Port] = field(default_factory=list)
    body: list[MInstr | Label] = field(default_factory=list)
    span: Span | None = None

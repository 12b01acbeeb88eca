"""The unit lint works on: decoded instructions with resolved targets, from either a
:class:`~ucc.ir.LoweredProgram` (precise spans) or an :class:`~ucc.backend.objfile.Object`
(spans from the source map), plus a forward dataflow helper over the forward-only CFG.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Iterable

from ..diag import Diagnostic, Span
from ..ir import Label, LoweredProgram, MInstr, Port, Register
from ..isa.table import BY_NAME, BRANCH, END, JUMP, Instr
from ..profile import Profile


@dataclass
class Op:
    addr: int
    ins: Instr
    args: list[int]
    span: Span | None = None
    flags: tuple[str, ...] = ()

    def get(self, kind: str) -> int | None:
        for k, v in zip(self.ins.operands, self.args):
            if k == kind:
                return v
        return None

    @property
    def reads(self) -> list[int]:
        return [v for k, v in zip(self.ins.operands, self.args) if k in ("ra", "rb")]

    @property
    def imm(self) -> int | None:
        k = self.ins.imm_kind
        return None if k is None else self.get(k)

    def successors(self, n: int) -> list[int]:
        """Forward successors (``n`` = falling off the end); backward edges are dropped."""
        k = self.ins.klass
        if k == END:
            return []
        nxt = [self.addr + 1]
        if k == JUMP:
            nxt = [self.get("target")]
        elif k == BRANCH:
            nxt = [self.addr + 1, self.get("target")]
        return [s for s in nxt if s is not None and self.addr < s <= n]


@dataclass
class Unit:
    name: str
    path: str
    profile: Profile
    registers: list[Register]
    inputs: list[Port]
    outputs: list[Port]
    ops: list[Op]
    cache: dict = field(default_factory=dict)

    def reg(self, index: int) -> Register | None:
        return next((r for r in self.registers if r.index == index), None)

    def reg_name(self, index: int) -> str:
        r = self.reg(index)
        if r is None:
            return f"r{index}"
        if r.kind in ("state", "param"):
            return f"'{r.name}'"
        return f"temporary '{r.name}' (r{index})" if r.name and r.name != f"r{index}" \
            else f"r{index}"

    def is_declared(self, index: int) -> bool:
        r = self.reg(index)
        return r is not None and r.kind in ("state", "param")

    def warning(self, code: str, message: str, span: Span | None, *notes: str) -> Diagnostic:
        return Diagnostic("warning", code, message, span or self.span,
                          [n for n in notes if n])

    @property
    def span(self) -> Span | None:
        return Span(self.path, 1, 1) if self.path else None


def from_program(prog: LoweredProgram, profile: Profile) -> Unit:
    symbols: dict[str, int] = {}
    addr = 0
    for item in prog.body:
        if isinstance(item, Label):
            symbols.setdefault(item.name, addr)
        else:
            addr += 1
    ops = []
    for item in prog.body:
        if isinstance(item, MInstr):
            ins = BY_NAME[item.mnemonic]
            args = [symbols.get(v, 0) if k == "target" and isinstance(v, str) else v
                    for k, v in zip(ins.operands, item.args)]
            ops.append(Op(len(ops), ins, list(args), item.span, tuple(item.flags)))
    return Unit(prog.name, prog.path, profile, list(prog.registers), list(prog.inputs),
                list(prog.outputs), ops)


def from_object(obj, profile: Profile, where: str = "<object>") -> Unit:
    from ..backend.disasm import decode_all
    ops = []
    for addr, (ins, vals) in enumerate(decode_all(obj, profile, where)):
        loc = obj.source_map[addr] if addr < len(obj.source_map) else None
        span = Span(loc.file, loc.line, loc.col) if loc else None
        flags = tuple(obj.flags[addr]) if addr < len(obj.flags) else ()
        ops.append(Op(addr, ins, vals, span, flags))
    return Unit(obj.name, obj.source or where, profile, list(obj.registers),
                list(obj.inputs), list(obj.outputs), ops)


def forward(unit: Unit, entry, step: Callable[[Op, object], object],
            join: Callable[[object, object], object],
            edges: Callable[[Op, object], Iterable[tuple[int, object]]] | None = None) -> list:
    """Forward dataflow in address order (exact for a DAG whose edges go forward).

    ``step(op, state)`` gives the state after ``op`` for every successor; or
    ``edges(op, state)`` yields ``(successor, state)`` pairs (branch refinement; a
    ``None`` state marks an infeasible edge).  Returns the state at the entry of every
    address (``None`` = unreachable), the last entry being the state falling off the end.
    """
    n = len(unit.ops)
    before: list = [None] * (n + 1)
    before[0] = entry
    for op in unit.ops:
        s = before[op.addr]
        if s is None:
            continue
        if edges is not None:
            pairs = edges(op, s)
        else:
            out = step(op, s)
            pairs = [(succ, out) for succ in op.successors(n)]
        for succ, out in pairs:
            if not op.addr < succ <= n or out is None:
                continue
            before[succ] = out if before[succ] is None else join(before[succ], out)
    return before

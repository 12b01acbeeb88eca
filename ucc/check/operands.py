"""Check: raw instruction operands (E03xx) — each operand's kind and range, from the ISA
table (``Instr.operands`` / ``Instr.syntax()``) and ``ucc.isa.encoding.operand_range``."""
from __future__ import annotations

from ..diag import did_you_mean
from ..isa.encoding import operand_range
from ..isa.table import Instr
from ..syntax import ast as A
from .codes import err
from .limits import check_trace

KIND_TEXT = {
    "rd": "a destination register", "ra": "a register", "rb": "a register",
    "simm": "a signed immediate", "uimm": "an unsigned immediate",
    "wimm": "a signed wide immediate", "hi": "an upper-bits immediate",
    "sh": "a shift amount / bit count", "pin": "an input port", "pout": "an output port",
    "tr": "a trace index", "target": "a label",
}


def _where(ins: Instr, n: int) -> str:
    return f"{ins.mnemonic}: operand {n} ({ins.operands[n - 1]})"


def resolve(low, ins: Instr, n: int, e: A.Expr):
    """The value of operand ``n`` (1-based) of raw instruction ``ins``: a register, port
    or trace index, an immediate, or a label name (targets)."""
    kind = ins.operands[n - 1]
    p = low.profile
    syntax = f"it is written '{ins.syntax()}'"
    if kind in ("rd", "ra", "rb"):
        if not isinstance(e, A.Name):
            c = _maybe_const(low, e)
            note = syntax
            if c is not None:
                note += "; for a constant use the immediate form or 'ldi'"
            raise err("E0301", f"{_where(ins, n)} must be a register, not an expression",
                      e.span, note)
        s = low.scopes.lookup(e.id)
        if s is None:
            raise err("E0202", f"unknown name '{e.id}'", e.span,
                      did_you_mean(e.id, low.scopes.visible_names()))
        if s.kind == "poison":
            from ..lower.scope import Silent
            raise Silent()
        if s.kind in ("state", "param", "let", "reg"):
            if s.kind == "reg" and s.reg >= p.registers:
                raise err("E0302", f"register {e.id} does not exist: the {p.name} profile "
                                   f"has r0..r{p.registers - 1}", e.span)
            if kind == "rd" and s.kind == "param":
                raise err("E0204", f"cannot write parameter '{e.id}'", e.span,
                          "parameters are set by the network and are read-only")
            return s.reg
        hint = {"in": "read an input port with 'rdin' first",
                "const": "use the immediate form (e.g. addi) or 'ldi' for constants",
                "out": "output ports are written with 'send'"}.get(s.kind, "")
        raise err("E0301", f"{_where(ins, n)} must be a register; '{e.id}' is "
                           f"{s.a_what()}", e.span, hint, syntax)
    if kind in ("pin", "pout"):
        want = "in" if kind == "pin" else "out"
        if isinstance(e, A.Name):
            s = low.scopes.lookup(e.id)
            if s is not None and s.kind == want:
                return s.index
            if s is not None and s.kind != "const":
                raise err("E0301", f"{_where(ins, n)} must be {KIND_TEXT[kind]}; '{e.id}' "
                                   f"is {s.a_what()}", e.span, syntax)
            if s is None:
                ports = [nm for nm, sy in low.scopes.globals.items() if sy.kind == want]
                raise err("E0202", f"unknown {'input' if want == 'in' else 'output'} port "
                                   f"'{e.id}'", e.span, did_you_mean(e.id, ports))
        v = _const(low, ins, n, e)
        return _ranged(ins, n, kind, v, e, p)
    if kind == "tr":
        v = _const(low, ins, n, e)
        check_trace(v, e.span, p)
        return v
    if kind == "target":
        if not isinstance(e, A.Name):
            raise err("E0301", f"{_where(ins, n)} must be a label", e.span, syntax)
        return low.scopes.frame.labels.get(e.id, e.id)
    v = _const(low, ins, n, e)            # immediates
    return _ranged(ins, n, kind, v, e, p)


def _maybe_const(low, e):
    try:
        return low.const_value(e)
    except Exception:
        return None


def _const(low, ins: Instr, n: int, e: A.Expr) -> int:
    v = low.const_value(e)
    if v is None:
        note = f"it is written '{ins.syntax()}'"
        if isinstance(e, A.Name):
            s = low.scopes.lookup(e.id)
            if s is not None and s.kind in ("state", "param", "let", "reg"):
                note += f"; '{e.id}' is {s.a_what()}: use the register form"
        raise err("E0301", f"{_where(ins, n)} must be {KIND_TEXT[ins.operands[n - 1]]} "
                           f"(a constant expression)", e.span, note)
    return v


def _ranged(ins: Instr, n: int, kind: str, v: int, e: A.Expr, p) -> int:
    lo, hi = operand_range(kind, p)
    if not lo <= v <= hi:
        note = ""
        if kind in ("simm", "uimm"):
            note = "load a wide constant into a register with 'ldi' (or lui + ori) and use " \
                   "the register form"
        raise err("E0302", f"{_where(ins, n)} = {v} is outside [{lo}, {hi}] on the "
                           f"{p.name} profile", e.span, note)
    return v

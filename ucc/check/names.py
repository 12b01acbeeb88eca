"""Check: names (E02xx) — reserved words, duplicate declarations, read-only targets."""
from __future__ import annotations

from ..diag import Span
from ..isa.table import MNEMONICS
from ..lower.consts import ALL_BUILTINS
from ..lower.scope import RAW_REG, Scopes, Sym
from .codes import err


def reserved_why(name: str) -> str | None:
    if name in MNEMONICS:
        return "an instruction mnemonic"
    if name in ALL_BUILTINS:
        return "a builtin function"
    if RAW_REG.match(name):
        return "a raw register name"
    return None


def check_new_name(scopes: Scopes, name: str, span: Span, local: bool) -> None:
    """Raise E0210 / E0203 if ``name`` cannot be declared here."""
    why = reserved_why(name)
    if why is not None:
        raise err("E0210", f"'{name}' is reserved ({why}) and cannot be declared", span)
    prev = scopes.local_conflict(name) if local else scopes.globals.get(name)
    if prev is not None:
        where = f"first declared here: {prev.span}" if prev.span else ""
        raise err("E0203", f"'{name}' is already declared as {prev.a_what()}", span, where)


def check_assignable(sym: Sym, name: str, span: Span) -> None:
    if sym.readonly:
        notes = {
            "param": "parameters are set by the network and are read-only; copy it into a "
                     "state register or a 'let' first",
            "in": "an input port is read-only: it holds this step's dendritic sum",
            "const": "constants are compile-time values",
            "out": "send a value with send(port, value)",
            "fn": "",
        }
        raise err("E0204", f"cannot assign to {sym.what()} '{name}'", span, notes[sym.kind])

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


def check_unexpanded_fn(fn, globals_: dict, builtins: set[str], mnemonics) -> list:
    """Name errors in the body of an inline fn that is never called (its body is not
    lowered, so nothing else would look at it): unknown names, functions, mnemonics."""
    from ..diag import did_you_mean
    from ..isa.table import BY_NAME
    from ..syntax import ast as A
    from ..syntax.parser import KEYWORDS
    from .codes import diag
    from .unsupported import TRANSCENDENTAL

    out = []
    scopes = [{p for p, _ in fn.params}]

    def known(name: str) -> bool:
        return any(name in s for s in scopes) or name in globals_ or \
            RAW_REG.match(name) is not None

    def visible():
        return sorted(set().union(*scopes) | {n for n, s in globals_.items()
                                              if s.kind != "fn"})

    def expr(e):
        if isinstance(e, A.Name):
            if not known(e.id):
                out.append(diag("E0202", f"unknown name '{e.id}'", e.span,
                                did_you_mean(e.id, visible()),
                                f"in inline fn '{fn.name}' (never called)"))
        elif isinstance(e, A.Unary):
            expr(e.operand)
        elif isinstance(e, A.Binary):
            expr(e.left)
            expr(e.right)
        elif isinstance(e, A.Call):
            if e.name not in builtins and e.name.lower() not in TRANSCENDENTAL and not (
                    e.name in globals_ and globals_[e.name].kind == "fn"):
                fns = [n for n, s in globals_.items() if s.kind == "fn"]
                out.append(diag("E0205", f"unknown function '{e.name}'", e.name_span,
                                did_you_mean(e.name, sorted(builtins) + fns),
                                f"in inline fn '{fn.name}' (never called)"))
            for a in e.args:
                expr(a)

    def stmts(ss):
        for s in ss:
            if isinstance(s, A.Let):
                expr(s.value)
                scopes[-1].add(s.name)
            elif isinstance(s, A.Assign):
                expr(A.Name(s.name_span, s.name))
                expr(s.value)
            elif isinstance(s, (A.Return,)):
                expr(s.value)
            elif isinstance(s, A.CallStmt):
                expr(s.call)
            elif isinstance(s, A.If):
                for c, b in s.arms:
                    expr(c)
                    scopes.append(set())
                    stmts(b.stmts)
                    scopes.pop()
                if s.orelse is not None:
                    scopes.append(set())
                    stmts(s.orelse.stmts)
                    scopes.pop()
            elif isinstance(s, A.Raw):
                ins = BY_NAME.get(s.mnemonic)
                if ins is None:
                    out.append(diag("E0201", f"unknown instruction '{s.mnemonic}'",
                                    s.mnem_span,
                                    did_you_mean(s.mnemonic, [*mnemonics, *KEYWORDS]),
                                    f"in inline fn '{fn.name}' (never called)"))
                    continue
                for kind, op in zip(ins.operands, s.operands):
                    if kind != "target":
                        expr(op)
    stmts(fn.body.stmts)
    return out

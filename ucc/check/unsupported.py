"""Check: constructs the ISA cannot execute (E05xx).

Division and modulo, decimal literals outside ``fx(...)`` and calls of transcendental
functions are reported here, once, over the whole module (dead code and unused inline
functions included).  Lowering then skips those constructs silently.
"""
from __future__ import annotations

import dataclasses
from fractions import Fraction

from ..diag import Diagnostic
from ..syntax import ast as A
from .codes import diag

TRANSCENDENTAL = {"sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh",
                  "tanh", "sqrt", "cbrt", "log", "log2", "log10", "ln", "exp", "exp2",
                  "pow", "hypot", "floor", "ceil", "round", "div", "mod", "recip"}

_NEWTON = ("build it from + - * and shifts: the library's fixed.uc (include <fixed.uc>) "
           "has recip12 (Newton-Raphson reciprocal) and polynomial helpers")


def _fx_hint(v: Fraction) -> str:
    q = v * 4096
    r = int(abs(q) + Fraction(1, 2))
    return f"write a fixed-point constant with fx(...), e.g. fx({float(v):g}, 12) = " \
           f"{-r if q < 0 else r}"


def check_module(mod: A.Module, user_fns: set[str]) -> list[Diagnostic]:
    out: list[Diagnostic] = []

    def visit(node, in_fx: bool = False) -> None:
        if isinstance(node, A.Binary) and node.op in ("/", "%"):
            what = "division" if node.op == "/" else "modulo"
            note = ("for a power of two use shr_round(a, n) or shr_floor(a, n) "
                    "(or a & (2^n - 1) for the remainder); otherwise " + _NEWTON)
            out.append(diag("E0501", f"'{node.op}' ({what}) is not supported: the ISA has "
                                     f"no division", node.op_span, note))
        elif isinstance(node, A.Float) and not in_fx:
            out.append(diag("E0502", f"decimal literal '{node.text}' outside fx(...): every "
                                     f"value is an integer", node.span, _fx_hint(node.value)))
        elif isinstance(node, A.Call):
            if node.name == "fx" and node.name not in user_fns:
                for i, a in enumerate(node.args):
                    if i > 0 and isinstance(a, A.Float):
                        out.append(diag("E0502", f"the fraction bits of fx(...) must be an "
                                                 f"integer, not '{a.text}'", a.span))
                        continue
                    visit(a, in_fx=(i == 0))
                return
            if node.name.lower() in TRANSCENDENTAL and node.name not in user_fns:
                out.append(diag("E0503", f"'{node.name}' is not in the ISA (no division, "
                                         f"floating point or transcendental functions)",
                                node.name_span,
                                "approximate it by a polynomial in fixed point (the paper "
                                "uses sin x ~ 0.98214x on [-0.418, 0.418]) or by Newton "
                                "iterations; " + _NEWTON))
        if isinstance(node, (A.Node, tuple, list)):
            children = node if isinstance(node, (tuple, list)) else \
                [getattr(node, f.name) for f in dataclasses.fields(node)]
            for c in children:
                if isinstance(c, (A.Node, tuple, list)):
                    visit(c, in_fx)

    visit(mod.items)
    return out

"""Check: labels of the lowered body (E0304 duplicate, E0305 undefined, E0306 backward).

Programs run to completion once per step, so every branch must go forward.  Compiler
labels start with '.', labels of inline-fn expansions carry a '.fnN' suffix; both are
shown to the user under their source name.
"""
from __future__ import annotations

from ..diag import Diagnostic, did_you_mean
from ..ir import Label
from ..isa.table import BY_NAME
from .codes import diag


def source_name(label: str) -> str:
    return label.split(".", 1)[0] if not label.startswith(".") else label


def check_labels(body: list) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    defined: dict[str, Label] = {}
    for item in body:
        if isinstance(item, Label):
            if item.name in defined:
                first = defined[item.name]
                out.append(diag("E0304", f"label '{source_name(item.name)}' is defined twice",
                                item.span, f"first defined here: {first.span}"
                                if first.span else ""))
            else:
                defined[item.name] = item
    user = sorted({source_name(n) for n in defined if not n.startswith(".")})
    seen: set[str] = set()
    for item in body:
        if isinstance(item, Label):
            seen.add(item.name)
            continue
        ins = BY_NAME[item.mnemonic]
        for kind, v in zip(ins.operands, item.args):
            if kind != "target" or not isinstance(v, str):
                continue
            if v not in defined:
                out.append(diag("E0305", f"undefined label '{source_name(v)}'", item.span,
                                did_you_mean(source_name(v), user)))
            elif v in seen:
                first = defined[v]
                out.append(diag("E0306", f"branch to '{source_name(v)}' goes backward",
                                item.span,
                                f"'{source_name(v)}' is defined before this branch, at "
                                f"{first.span}" if first.span else "",
                                "branches go forward only: a program runs to completion "
                                "once per time step, so loops must be unrolled"))
    return out

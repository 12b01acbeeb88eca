"""Assembler: a lowered program (``ucc.ir``) -> an :class:`~ucc.backend.objfile.Object`.

Resolves labels to word addresses, checks every operand against its field (through the
ISA table and the profile), encodes, and records symbols, the source map and the source
lines each word came from.
"""
from __future__ import annotations

from ..diag import DiagnosticError, SOURCES, error
from ..ir import Label, LoweredProgram, MInstr
from ..isa.encoding import encode, operand_range
from ..isa.table import BY_NAME
from ..profile import Profile
from .objfile import Object, SourceLoc


def assemble(prog: LoweredProgram, profile: Profile) -> Object:
    # pass 1: addresses
    symbols: dict[str, int] = {}
    addr = 0
    for item in prog.body:
        if isinstance(item, Label):
            if item.name in symbols:
                raise error("E0304", f"label '{item.name}' is defined twice", item.span)
            symbols[item.name] = addr
        else:
            addr += 1
    if addr > profile.program_words:
        raise error("E0401", f"program '{prog.name}' needs {addr} words; the {profile.name} "
                             f"profile allows {profile.program_words}", prog.span,
                    "split the neuron into two populations, or simplify it")
    # pass 2: encode
    words: list[int] = []
    smap: list[SourceLoc | None] = []
    flags: list[list[str]] = []
    lines: dict[str, dict[int, str]] = {}
    errors = []
    for item in prog.body:
        if isinstance(item, Label):
            continue
        assert isinstance(item, MInstr)
        ins = BY_NAME[item.mnemonic]
        values = []
        for kind, v in zip(ins.operands, item.args):
            if kind == "target" and isinstance(v, str):
                if v not in symbols:
                    errors.append(error("E0305", f"undefined label '{v}'", item.span))
                    v = 0
                else:
                    v = symbols[v]
            lo, hi = operand_range(kind, profile)
            if not lo <= v <= hi:
                errors.append(error("E0302", f"{ins.mnemonic}: operand {kind} = {v} is outside "
                                             f"[{lo}, {hi}] on the {profile.name} profile",
                                    item.span))
                v = lo
            values.append(v)
        words.append(encode(ins, values, profile))
        if item.span is not None:
            smap.append(SourceLoc(item.span.file, item.span.line, item.span.col))
            text = SOURCES.line(item.span.file, item.span.line)
            if text is not None:
                lines.setdefault(item.span.file, {})[item.span.line] = text
        else:
            smap.append(None)
        flags.append(list(item.flags))
    if errors:
        raise DiagnosticError([d for e in errors for d in e.diagnostics])
    return Object(name=prog.name, profile=profile.name, words=words,
                  registers=list(prog.registers), inputs=list(prog.inputs),
                  outputs=list(prog.outputs), symbols=symbols, source_map=smap,
                  flags=flags, source=prog.path, lines=lines)

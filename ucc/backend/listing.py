"""Listings: one line per word — address, word in hex, disassembly, and the source
``file:line`` and text it came from (from ``Object.source_map`` / ``Object.lines``).
Labels (the object's symbols) are shown on their own line before their word.
"""
from __future__ import annotations

import os

from ..profile import Profile
from .disasm import decode_all, format_instr, make_names
from .objfile import Object


def _rel(path: str) -> str:
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return path
    return path if rel.startswith("..") else rel


def listing(obj: Object, profile: Profile, where: str = "<object>") -> str:
    decoded = decode_all(obj, profile, where)
    names = make_names(obj, decoded, any_symbol=True)
    labels: dict[int, list[str]] = {}
    for name, addr in sorted(obj.symbols.items(), key=lambda kv: (kv[1], kv[0])):
        labels.setdefault(addr, []).append(name)
    for addr, name in names.labels.items():
        if name not in labels.get(addr, []):
            labels.setdefault(addr, []).append(name)
    regs = ", ".join(f"r{r.index}={r.name}" for r in sorted(obj.registers, key=lambda r: r.index))
    width = (profile.word_bits + 3) // 4
    from ..analysis.cycles import worst_case_cycles
    from ..analysis.unit import from_object
    cycles = worst_case_cycles(from_object(obj, profile, where))
    out = [f"; {obj.name}: {len(obj.words)} words, chip profile {profile.name}, worst case "
           f"{cycles} cycles per step (budget {profile.cycle_budget})",
           f"; registers: {regs or '-'}",
           f"; inputs: {', '.join(p.name for p in obj.inputs) or '-'}; "
           f"outputs: {', '.join(p.name for p in obj.outputs) or '-'}",
           f"; {'addr':<4}  {'word':<{width}}  {'instruction':<24}  source"]
    for addr, (ins, vals) in enumerate(decoded):
        for name in labels.get(addr, []):
            out.append(f"{'':{10 + width}}{name}:")
        text = format_instr(ins, vals, names)
        loc = obj.source_map[addr] if addr < len(obj.source_map) else None
        src = ""
        if loc is not None:
            line = obj.lines.get(loc.file, {}).get(loc.line)
            src = f"{_rel(loc.file)}:{loc.line}"
            if line is not None:
                src += "  " + line.strip()
        flags = obj.flags[addr] if addr < len(obj.flags) else []
        if flags:
            src += f"  [{', '.join(flags)}]"
        out.append(f"  {addr:04x}  {obj.words[addr]:0{width}x}  {text:<24}  {src}".rstrip())
    for name in labels.get(len(decoded), []):
        out.append(f"{'':{10 + width}}{name}:")
    return "\n".join(out) + "\n"


def words_text(obj: Object, profile: Profile) -> str:
    """One word per line in hex (``--emit words``), for loaders and diffing."""
    width = (profile.word_bits + 3) // 4
    return "".join(f"{w:0{width}x}\n" for w in obj.words)

"""Disassembler: an object's words -> ``.uc`` source that compiles back to the same words.

Every word is decoded through the ISA table (:func:`ucc.isa.encoding.decode`).  The
output declares the ports (in index order), the state registers and parameters (in
register-index order, so the compiler allocates the same registers), then lists raw
instructions with generated labels for branch targets.  Registers that are neither
state nor parameter print as ``rN``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..diag import error
from ..isa.encoding import EncodingError, decode
from ..isa.table import MNEMONICS, Instr
from ..profile import Profile
from .objfile import Object

KEYWORDS = frozenset("neuron in out state param const inline fn let if else return "
                     "include end".split())
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_RAW_REG = re.compile(r"r[0-9]+\Z")


def is_plain_name(name: str) -> bool:
    """A name the source language accepts as a user identifier."""
    if not isinstance(name, str):
        return False
    return bool(_IDENT.match(name)) and name not in KEYWORDS and name not in MNEMONICS \
        and not _RAW_REG.match(name)


@dataclass
class Names:
    """How operands print: register, port and label names of one object."""
    regs: dict[int, str] = field(default_factory=dict)
    params: set[int] = field(default_factory=set)
    inputs: dict[int, str] = field(default_factory=dict)
    outputs: dict[int, str] = field(default_factory=dict)
    labels: dict[int, str] = field(default_factory=dict)

    def reg(self, i: int) -> str:
        return self.regs.get(i, f"r{i}")


def decode_all(obj: Object, profile: Profile, where: str = "<object>"
               ) -> list[tuple[Instr, list[int]]]:
    obj.check_indices(profile, where)
    out = []
    for addr, w in enumerate(obj.words):
        try:
            out.append(decode(w, profile))
        except EncodingError as e:
            raise error("E0902", f"{where}: word {addr}: {e}", None,
                        f"decoded with the {profile.name} chip profile; "
                        "pass --chip if the object was built for another") from None
    return out


def make_names(obj: Object, decoded: list[tuple[Instr, list[int]]],
               any_symbol: bool = False) -> Names:
    """Operand names.  ``any_symbol``: label targets may use any symbol of the object
    (listings); otherwise only names the source language accepts (disassembly)."""
    n = Names()
    taken: set[str] = set()
    for r in sorted(obj.registers, key=lambda r: r.index):
        if r.kind in ("state", "param") and is_plain_name(r.name) and r.name not in taken:
            n.regs[r.index] = r.name
            taken.add(r.name)
            if r.kind == "param":
                n.params.add(r.index)
    for table, ports, prefix in ((n.inputs, obj.inputs, "in"), (n.outputs, obj.outputs, "out")):
        for p in ports:
            if is_plain_name(p.name) and p.name not in taken:
                table[p.index] = p.name
                taken.add(p.name)
    # ports referenced by a word but not declared get a generated name
    for ins, vals in decoded:
        for kind, v in zip(ins.operands, vals):
            table, prefix = {"pin": (n.inputs, "in"), "pout": (n.outputs, "out")}.get(
                kind, (None, ""))
            if table is not None and v not in table:
                table[v] = _fresh(f"{prefix}{v}", taken)
    # labels: the object's symbols where they are plain names, else L<addr>
    targets = sorted({v for ins, vals in decoded for k, v in zip(ins.operands, vals)
                      if k == "target"})
    by_addr: dict[int, list[str]] = {}
    for name, addr in sorted(obj.symbols.items(), key=lambda kv: (kv[1], kv[0])):
        by_addr.setdefault(addr, []).append(name)
    for t in targets:
        good = [s for s in by_addr.get(t, [])
                if (any_symbol or is_plain_name(s)) and s not in taken]
        n.labels[t] = _fresh(good[0] if good else f"L{t}", taken)
    return n


def _fresh(base: str, taken: set[str]) -> str:
    name, k = base, 1
    while name in taken:
        k += 1
        name = f"{base}_{k}"
    taken.add(name)
    return name


def format_operand(kind: str, v: int, names: Names) -> str:
    if kind == "rd" and v in names.params:
        return f"r{v}"          # parameters are read-only by name; raw rN may write them
    if kind in ("rd", "ra", "rb"):
        return names.reg(v)
    if kind == "pin":
        return names.inputs.get(v, str(v))
    if kind == "pout":
        return names.outputs.get(v, str(v))
    if kind == "target":
        return names.labels.get(v, str(v))
    if kind == "uimm":
        return f"{v:#x}" if v > 9 else str(v)
    return str(v)


def format_instr(ins: Instr, vals: list[int], names: Names) -> str:
    ops = ", ".join(format_operand(k, v, names) for k, v in zip(ins.operands, vals))
    return f"{ins.mnemonic:<6} {ops}".rstrip() if ops else ins.mnemonic


def type_str(lo: int, hi: int, profile: Profile) -> str:
    """``iN``/``uN`` when the range is exactly one, else ``lo..hi``."""
    for n in range(1, profile.state_bits + 1):
        if (lo, hi) == Profile.srange(n):
            return f"i{n}"
        if n < profile.state_bits and (lo, hi) == Profile.urange(n):
            return f"u{n}"
    return f"{lo}..{hi}"


def disassemble(obj: Object, profile: Profile, where: str = "<object>",
                annotate: bool = False) -> str:
    """``.uc`` source for ``obj``; ``annotate`` adds each word's source line as a
    comment (from the object's source map)."""
    decoded = decode_all(obj, profile, where)
    names = make_names(obj, decoded)
    out = [f"// disassembled from {where} ({len(obj.words)} words, chip profile "
           f"{profile.name}) by ucc disasm", ""]
    if is_plain_name(obj.name):
        out.append(f"neuron {obj.name}")
        out.append("")
    # ports: declare every index up to the highest one used, in index order
    for ports, table, direction in ((obj.inputs, names.inputs, "in"),
                                    (obj.outputs, names.outputs, "out")):
        rng = {p.index: (p.lo, p.hi) for p in ports}
        top = max(list(table) + [-1])
        for i in range(top + 1):
            name = table.get(i) or _fresh(f"{direction}{i}", set(names.inputs.values())
                                          | set(names.outputs.values()) | set(names.regs.values()))
            table[i] = name
            decl = f"{direction:<3} {name}"
            if i in rng and rng[i] != profile.payload_range:
                decl += f": {rng[i][0]}..{rng[i][1]}"
            out.append(decl)
    for r in sorted(obj.registers, key=lambda r: r.index):
        if r.index in names.regs:
            out.append(f"{r.kind:<5} {names.regs[r.index]}: {type_str(r.lo, r.hi, profile)}"
                       f" = {r.init}")
    out.append("")
    for addr, (ins, vals) in enumerate(decoded):
        if addr in names.labels:
            out.append(f"{names.labels[addr]}:")
        line = f"    {format_instr(ins, vals, names)}"
        if annotate:
            line = f"{line:<32}{_source_comment(obj, addr)}".rstrip()
        out.append(line)
    if len(decoded) in names.labels:
        out.append(f"{names.labels[len(decoded)]}:")
    if not decoded or decoded[-1][0].klass != "end":
        out.append("// note: the object does not end with 'end'; compiling this appends one")
    return "\n".join(out) + "\n"


def _source_comment(obj: Object, addr: int) -> str:
    loc = obj.source_map[addr] if addr < len(obj.source_map) else None
    if loc is None:
        return ""
    text = obj.lines.get(loc.file, {}).get(loc.line, "")
    text = " ".join(str(text).split())
    return f"// {loc.file}:{loc.line}" + (f"  {text}" if text else "")

"""A loaded neuron program: the object's words decoded once, ready for both engines.

Both engines execute the *words* of a :class:`ucc.backend.objfile.Object`, decoded through
the ISA table (``ucc.isa.encoding.decode``).  Decoding happens once, at load time, into a
list of :class:`Op` records; the engines never look at the AST or at mnemonics.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ucc.backend.objfile import Object
from ucc.diag import error
from ucc.isa.encoding import EncodingError, decode
from ucc.isa.table import BRANCH, JUMP, Instr
from ucc.profile import Profile


@dataclass(frozen=True)
class Op:
    """One decoded instruction word."""
    addr: int
    ins: Instr
    klass: str
    cycles: int
    rd: int = 0
    ra: int = 0
    rb: int = 0
    imm: int = 0
    port: int = 0          # pin / pout / tr
    target: int = 0

    def text(self, names: dict[int, str] | None = None, ports: dict | None = None) -> str:
        vals = []
        ports = ports or {}
        for kind in self.ins.operands:
            if kind in ("rd", "ra", "rb"):
                r = getattr(self, kind)
                vals.append(names.get(r, f"r{r}") if names else f"r{r}")
            elif kind in ("pin", "pout"):
                vals.append(ports.get((kind, self.port), f"p{self.port}"))
            elif kind == "tr":
                vals.append(f"y{self.port}")
            elif kind == "target":
                vals.append(f"@{self.target}")
            else:
                vals.append(str(self.imm))
        return (self.ins.mnemonic + " " + ", ".join(vals)).strip()


@dataclass
class Program:
    """A decoded program plus the names the network file and the host use."""
    obj: Object
    path: str
    ops: list[Op]
    reg_index: dict[str, int] = field(default_factory=dict)
    reg_kind: dict[str, str] = field(default_factory=dict)
    inputs: dict[str, int] = field(default_factory=dict)
    outputs: dict[str, int] = field(default_factory=dict)
    init: dict[int, int] = field(default_factory=dict)     # register index -> initial value
    max_cycles: int = 0                                     # worst case along any path

    @property
    def name(self) -> str:
        return self.obj.name

    def reg_names(self) -> dict[int, str]:
        return {i: n for n, i in self.reg_index.items()}

    def port_names(self) -> dict[tuple[str, int], str]:
        d = {("pin", i): n for n, i in self.inputs.items()}
        d.update({("pout", i): n for n, i in self.outputs.items()})
        return d

    def where(self, addr: int) -> str:
        """'file:line: text' for a word address (from the source map), or '@addr'."""
        o = self.obj
        loc = o.source_map[addr] if addr < len(o.source_map) else None
        if loc is None:
            return f"{self.path}: word {addr}"
        text = o.source_line(addr)
        head = f"{loc.file}:{loc.line}:{loc.col}"
        return f"{head}: {text.strip()}" if text else head


def load_program(obj: Object, profile: Profile, path: str) -> Program:
    """Decode and check an object for execution (raises DiagnosticError on a bad object)."""
    obj.check_indices(profile, path)       # registers and ports the profile has (E0904)
    ops: list[Op] = []
    n = len(obj.words)
    for addr, word in enumerate(obj.words):
        try:
            ins, values = decode(word, profile)
        except EncodingError as e:
            raise error("E1301", f"{path}: word {addr}: {e}") from None
        f: dict[str, int] = {}
        for kind, v in zip(ins.operands, values):
            if kind in ("rd", "ra", "rb"):
                f[kind] = v
            elif kind in ("pin", "pout", "tr"):
                f["port"] = v
            elif kind == "target":
                f["target"] = v
            else:
                f["imm"] = v
        if ins.klass in (BRANCH, JUMP):
            t = f["target"]
            if t <= addr or t > n:
                raise error("E1302", f"{path}: word {addr}: {ins.mnemonic} target {t} is not "
                                     f"a forward address in (addr, {n}]",
                            None, "branches go forward only, so every step terminates")
        ops.append(Op(addr, ins, ins.klass, ins.cycles, **f))
    # worst-case cycles along any path (forward-only branches: one backward pass)
    worst = [0] * (n + 1)
    for op in reversed(ops):
        a = op.addr
        if op.klass == "end":
            worst[a] = op.cycles
        elif op.klass == JUMP:
            worst[a] = op.cycles + worst[op.target]
        elif op.klass == BRANCH:
            worst[a] = op.cycles + max(worst[a + 1], worst[op.target])
        else:
            worst[a] = op.cycles + worst[a + 1]
    prog = Program(obj=obj, path=path, ops=ops, max_cycles=worst[0] if n else 0)
    for r in obj.registers:
        prog.reg_index[r.name] = r.index
        prog.reg_kind[r.name] = r.kind
        if r.kind in ("state", "param") and r.init:
            prog.init[r.index] = r.init
    for p in obj.inputs:
        prog.inputs[p.name] = p.index
    for p in obj.outputs:
        prog.outputs[p.name] = p.index
    return prog


def resolve_register(prog: Program, name: str, profile: Profile) -> int | None:
    """Register index of a register name or ``rN``; None if unknown."""
    if name in prog.reg_index:
        return prog.reg_index[name]
    if len(name) > 1 and name[0] == "r" and name[1:].isdigit():
        k = int(name[1:])
        if 0 <= k < profile.registers:
            return k
    return None

"""Symbols, scopes and the register allocator of the lowering stage."""
from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..check.codes import err
from ..diag import Span
from ..profile import Profile

RAW_REG = re.compile(r"r([0-9]+)\Z")


class Silent(Exception):
    """Abandon the current statement: its problem was already reported."""


@dataclass
class Sym:
    kind: str                    # state param let const in out fn reg poison
    name: str
    span: Span | None = None
    reg: int | None = None       # state/param/let/reg
    value: int | None = None     # const
    index: int | None = None     # in/out port index
    decl: object = None          # FnDecl for fn

    @property
    def readonly(self) -> bool:
        return self.kind in ("param", "const", "in", "out", "fn")

    def a_what(self) -> str:
        w = self.what()
        return ("an " if w[0] in "aeiou" else "a ") + w

    def what(self) -> str:
        return {"state": "state register", "param": "parameter", "let": "temporary",
                "dead-let": "temporary",
                "const": "constant", "in": "input port", "out": "output port",
                "fn": "inline function", "reg": "register", "poison": "name"}[self.kind]


@dataclass
class Frame:
    """The main body, or one expansion of an inline function."""
    fn: str | None
    blocks: list[dict[str, Sym]] = field(default_factory=lambda: [{}])
    labels: dict[str, str] = field(default_factory=dict)   # source label -> emitted name
    call_span: Span | None = None


class Scopes:
    def __init__(self) -> None:
        self.globals: dict[str, Sym] = {}
        self.frames: list[Frame] = [Frame(None)]

    @property
    def frame(self) -> Frame:
        return self.frames[-1]

    def lookup(self, name: str) -> Sym | None:
        for b in reversed(self.frame.blocks):
            if name in b:
                return b[name]
        s = self.globals.get(name)
        if s is not None:
            return s
        m = RAW_REG.match(name)
        if m:
            return Sym("reg", name, None, reg=int(m.group(1)))
        return None

    def local_conflict(self, name: str) -> Sym | None:
        """A symbol that a new local ``name`` would clash with."""
        for b in self.frame.blocks:
            if name in b:
                return b[name]
        if self.frame.fn is None:
            return self.globals.get(name)
        return None

    def visible_names(self) -> list[str]:
        names = set(self.globals)
        for b in self.frame.blocks:
            names |= set(b)
        return sorted(n for n, s in ((n, self.lookup(n)) for n in names)
                      if s is not None and s.kind != "fn")

    def push_block(self) -> None:
        self.frame.blocks.append({})

    def pop_block(self) -> dict[str, Sym]:
        return self.frame.blocks.pop()


class RegAlloc:
    """Temporaries live in the registers above state and params, minus raw-reserved ones;
    the lowest free register is handed out first."""

    def __init__(self, profile: Profile, fixed: int, reserved: set[int]):
        self.profile = profile
        self.fixed = fixed
        self.reserved = {r for r in reserved if r >= fixed and r < profile.registers}
        self.free = sorted(set(range(fixed, profile.registers)) - self.reserved)
        self.owner: dict[int, str] = {}     # live register -> description
        self.lets: dict[int, str] = {}

    def alloc(self, span: Span | None, what: str = "an intermediate value",
              let: str | None = None) -> int:
        if not self.free:
            p = self.profile
            parts = [f"{self.fixed} hold state/params"]
            if self.lets:
                parts.append(f"{len(self.lets)} hold 'let' temporaries "
                             f"({', '.join(sorted(self.lets.values()))})")
            if self.reserved:
                parts.append(f"{len(self.reserved)} are reserved by raw "
                             + ", ".join(f"r{r}" for r in sorted(self.reserved)))
            inter = len(self.owner) - len(self.lets)
            if inter:
                parts.append(f"{inter} hold intermediate values of this statement")
            raise err("E0402", f"out of registers for {what}: the {p.name} profile has "
                               f"{p.registers} registers; " + "; ".join(parts), span,
                      "simplify the expression, or end the scope of some 'let's earlier")
        r = self.free.pop(0)
        self.owner[r] = what
        if let is not None:
            self.lets[r] = let
        return r

    def release(self, r: int) -> None:
        if r in self.owner:
            del self.owner[r]
            self.lets.pop(r, None)
            self.free.append(r)
            self.free.sort()

"""The object file (``.ucx``): words, symbols, register/port layout and a source map.

A ``.ucx`` file is JSON (``"format": "ucx/1"``) so that any tool can read it.  The VM
loads objects and executes the *words*, decoded through the ISA table, never the AST.
Files are written atomically (temporary file + rename).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from ..atomic import write_atomic  # noqa: F401  (re-exported)
from ..diag import DiagnosticError, did_you_mean_file, error
from ..ir import Port, Register
from ..isa.encoding import EncodingError, decode
from ..isa.table import Instr
from ..profile import Profile

FORMAT = "ucx/1"


@dataclass
class SourceLoc:
    file: str
    line: int
    col: int

    def to_list(self) -> list:
        return [self.file, self.line, self.col]


@dataclass
class Object:
    name: str
    profile: str
    words: list[int]
    registers: list[Register]
    inputs: list[Port]
    outputs: list[Port]
    symbols: dict[str, int] = field(default_factory=dict)
    source_map: list[SourceLoc | None] = field(default_factory=list)
    flags: list[list[str]] = field(default_factory=list)
    source: str = ""                       # path of the main source file
    lines: dict[str, dict[int, str]] = field(default_factory=dict)  # file -> line -> text

    # ------------------------------------------------------------ views
    def decoded(self, profile: Profile) -> list[tuple[Instr, list[int]]]:
        return [decode(w, profile) for w in self.words]

    def register(self, name: str) -> Register | None:
        return next((r for r in self.registers if r.name == name), None)

    def input(self, name: str) -> Port | None:
        return next((p for p in self.inputs if p.name == name), None)

    def output(self, name: str) -> Port | None:
        return next((p for p in self.outputs if p.name == name), None)

    def source_line(self, addr: int) -> str | None:
        loc = self.source_map[addr] if addr < len(self.source_map) else None
        if loc is None:
            return None
        return self.lines.get(loc.file, {}).get(loc.line)

    # ------------------------------------------------------------ JSON
    def to_dict(self) -> dict:
        return {
            "format": FORMAT,
            "name": self.name,
            "profile": self.profile,
            "source": self.source,
            "words": [f"{w:#010x}" for w in self.words],
            "symbols": self.symbols,
            "registers": [r.to_dict() for r in self.registers],
            "inputs": [p.to_dict() for p in self.inputs],
            "outputs": [p.to_dict() for p in self.outputs],
            "source_map": [loc.to_list() if loc else None for loc in self.source_map],
            "flags": self.flags,
            "lines": {f: {str(k): v for k, v in d.items()} for f, d in self.lines.items()},
        }

    @classmethod
    def from_dict(cls, d: dict, where: str = "<object>") -> "Object":
        try:
            if d.get("format") != FORMAT:
                raise error("E0901", f"not a ucc object (expected format '{FORMAT}', "
                                     f"got {d.get('format')!r})", None, f"file: {where}")
            words = [int(w, 16) if isinstance(w, str) else int(w) for w in d["words"]]
            regs = [Register(r["name"], int(r["index"]), r["kind"], int(r["lo"]), int(r["hi"]),
                             int(r.get("init", 0))) for r in d["registers"]]
            ins = [Port(p["name"], int(p["index"]), "in", int(p["lo"]), int(p["hi"]))
                   for p in d["inputs"]]
            outs = [Port(p["name"], int(p["index"]), "out", int(p["lo"]), int(p["hi"]))
                    for p in d["outputs"]]
            smap = [SourceLoc(str(x[0]), int(x[1]), int(x[2])) if x else None
                    for x in d.get("source_map", [])]
            lines = {f: {int(k): str(v) for k, v in m.items()}
                     for f, m in d.get("lines", {}).items()}
            return cls(name=str(d["name"]), profile=str(d["profile"]), words=words,
                       registers=regs, inputs=ins, outputs=outs,
                       symbols={str(k): int(v) for k, v in d.get("symbols", {}).items()},
                       source_map=smap, flags=[list(f) for f in d.get("flags", [])],
                       source=str(d.get("source", "")), lines=lines)
        except DiagnosticError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError, IndexError) as e:
            raise error("E0901", f"malformed ucc object: {type(e).__name__}: {e}", None,
                        f"file: {where}") from None

    def check_indices(self, profile: Profile, where: str = "<object>") -> None:
        """Every register and port has an index the profile has (a mangled object could
        name port 2^31: the disassembler declares every port up to the highest, and the
        VM indexes its register file by them)."""
        for what, items, n in (("register", self.registers, profile.registers),
                               ("input port", self.inputs, profile.input_ports),
                               ("output port", self.outputs, profile.output_ports)):
            for x in items:
                if not 0 <= x.index < n:
                    raise error("E0904", f"{where}: {what} '{x.name}' has index {x.index}, "
                                         f"outside 0..{n - 1}", None,
                                f"the {profile.name} chip profile has {n} {what}s; pass "
                                "--chip if the object was built for another")

    def validate(self, profile: Profile, where: str = "<object>") -> None:
        """Check that every word decodes under ``profile``."""
        for addr, w in enumerate(self.words):
            try:
                decode(w, profile)
            except EncodingError as e:
                raise error("E0902", f"{where}: word {addr}: {e}") from None


def save(obj: Object, path: str | Path) -> None:
    write_atomic(path, json.dumps(obj.to_dict(), indent=1) + "\n")


def load(path: str | Path) -> Object:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error("E0903", f"{path}: no such object file", None,
                    did_you_mean_file(path)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise error("E0901", f"{path}: not a ucc object file ({type(e).__name__}: {e})") from None
    return loads(text, str(path))


def loads(text: str, path: str = "<object>") -> Object:
    """An object from its JSON text (``path``: its name in diagnostics)."""
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as e:
        raise error("E0901", f"{path}: not a ucc object file ({type(e).__name__}: {e})") from None
    if not isinstance(data, dict):
        raise error("E0901", f"{path}: not a ucc object file (top level is not an object)")
    return Object.from_dict(data, str(path))

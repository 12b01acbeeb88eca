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
from ..files import read_regular
from ..ir import Port, Register
from ..isa.encoding import EncodingError, decode
from ..isa.table import Instr
from ..profile import Profile

FORMAT = "ucx/1"
MAX_OBJECT_BYTES = 50 << 20
NAME = __import__("re").compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
KINDS = ("state", "param", "temp")


def _int(v, what: str, lo: int = -(1 << 63), hi: int = (1 << 63) - 1) -> int:
    """A JSON integer (not a bool, float or string) within [lo, hi]."""
    if not isinstance(v, int) or isinstance(v, bool):
        raise ValueError(f"{what}: expected an integer, got {v!r}"[:200])
    if not lo <= v <= hi:
        raise ValueError(f"{what}: {v} is outside {lo} .. {hi}"[:200])
    return v


def _name(v, what: str) -> str:
    if not isinstance(v, str) or not NAME.match(v):
        raise ValueError(f"{what}: expected a name, got {v!r}"[:200])
    return v


def _word(v) -> int:
    if isinstance(v, str):
        if len(v) > 18:
            raise ValueError(f"word {v[:20]!r}...: too long")
        return int(v, 16)
    return _int(v, "word", 0, (1 << 64) - 1)


def _register(r: dict) -> Register:
    name = _name(r["name"], "register name")
    kind = r["kind"]
    if kind not in KINDS:
        raise ValueError(f"register {name}: kind {kind!r} is not one of {', '.join(KINDS)}")
    lo, hi = _int(r["lo"], f"register {name} lo"), _int(r["hi"], f"register {name} hi")
    init = _int(r.get("init", 0), f"register {name} init")
    if lo > hi or not lo <= init <= hi:
        raise ValueError(f"register {name}: init {init} and range {lo}..{hi} disagree")
    return Register(name, _int(r["index"], f"register {name} index", 0, 1 << 16), kind,
                    lo, hi, init)


def _port(q: dict, direction: str) -> Port:
    name = _name(q["name"], f"{direction}put port name")
    lo, hi = _int(q["lo"], f"port {name} lo"), _int(q["hi"], f"port {name} hi")
    if lo > hi:
        raise ValueError(f"port {name}: range {lo}..{hi} is empty")
    return Port(name, _int(q["index"], f"port {name} index", 0, 1 << 16), direction, lo, hi)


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
            words = [_word(w) for w in d["words"]]
            regs = [_register(r) for r in d["registers"]]
            ins = [_port(q, "in") for q in d["inputs"]]
            outs = [_port(q, "out") for q in d["outputs"]]
            for what, items in (("register", regs), ("input port", ins),
                                ("output port", outs)):
                names = [x.name for x in items]
                indices = [x.index for x in items]
                if len(set(names)) != len(names) or len(set(indices)) != len(indices):
                    raise ValueError(f"two {what}s share a name or an index")
            smap = [SourceLoc(str(x[0]), _int(x[1], "source_map line", 0, 1 << 31),
                              _int(x[2], "source_map column", 0, 1 << 31)) if x else None
                    for x in d.get("source_map", [])]
            lines = {f: {int(k): str(v) for k, v in m.items()}
                     for f, m in d.get("lines", {}).items()}
            return cls(name=_name(d["name"], "program name"),
                       profile=str(d["profile"]), words=words,
                       registers=regs, inputs=ins, outputs=outs,
                       symbols={str(k): _int(v, f"symbol {k}", 0, 1 << 16)
                                for k, v in d.get("symbols", {}).items()},
                       source_map=smap, flags=[list(f) for f in d.get("flags", [])],
                       source=str(d.get("source", "")), lines=lines)
        except DiagnosticError:
            raise
        except KeyError as e:
            raise error("E0901", f"malformed ucc object: missing key {e}", None,
                        f"file: {where}") from None
        except (TypeError, ValueError, AttributeError, IndexError) as e:
            raise error("E0901", f"malformed ucc object: {type(e).__name__}: {e}", None,
                        f"file: {where}") from None

    def check_indices(self, profile: Profile, where: str = "<object>") -> None:
        """Every register and port has an index the profile has (a mangled object could
        name port 2^31: the disassembler declares every port up to the highest, and the
        VM indexes its register file by them), and every register's range and initial
        value fit the profile's state."""
        lo, hi = profile.state_range
        for r in self.registers:
            if not (lo <= r.lo and r.hi <= hi):
                raise error("E0904", f"{where}: register '{r.name}' has range "
                                     f"{r.lo}..{r.hi}, outside the {profile.state_bits}-bit "
                                     f"state {lo}..{hi}", None,
                            f"the {profile.name} chip profile; pass --chip if the object "
                            "was built for another")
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
        text = read_regular(p, MAX_OBJECT_BYTES).decode("utf-8")
    except FileNotFoundError:
        raise error("E0903", f"{path}: no such object file", None,
                    did_you_mean_file(path)) from None
    except OSError as e:
        raise error("E0901", f"{path}: cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise error("E0901", f"{path}: not a ucc object file (not UTF-8 text at byte "
                             f"{e.start})") from None
    return loads(text, str(path))


def loads(text: str, path: str = "<object>") -> Object:
    """An object from its JSON text (``path``: its name in diagnostics)."""
    try:
        data = json.loads(text)
    except RecursionError:
        raise error("E0901", f"{path}: not a ucc object file (nested too deeply)") from None
    except ValueError as e:                    # JSONDecodeError, a 5,000-digit integer
        raise error("E0901", f"{path}: not a ucc object file "
                             f"({type(e).__name__}: {str(e)[:200]})") from None
    if not isinstance(data, dict):
        raise error("E0901", f"{path}: not a ucc object file (top level is not an object)")
    return Object.from_dict(data, str(path))

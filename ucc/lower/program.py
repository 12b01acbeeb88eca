"""The lowering driver: source file -> :class:`~ucc.ir.LoweredProgram`.

Pass 1 reads declarations (following includes), pass 2 lowers the body statement by
statement (collecting diagnostics and carrying on), then the body-level checks run
(labels, reachability, program length).  Any error raises one DiagnosticError with
every diagnostic found.
"""
from __future__ import annotations

import dataclasses
import os

from ..check.codes import err
from ..check.labels import check_labels
from ..check.limits import check_program_words
from ..check.reachability import check_reachability
from ..check.names import check_unexpanded_fn
from ..check.unsupported import check_module
from ..diag import SOURCES, Diagnostic, DiagnosticError, Span
from ..files import MAX_SOURCE_BYTES, FileTooLarge, read_regular
from ..ir import Label, LoweredProgram, MInstr
from ..isa.kernels import Scalar
from ..isa.table import BY_NAME, MNEMONICS
from ..library import search_path
from ..profile import Profile
from ..syntax import ast as A
from ..syntax.parser import parse
from .consts import ALL_BUILTINS, ConstMixin
from .decls import DeclMixin
from .expr import ExprMixin
from .scope import RAW_REG, RegAlloc, Scopes
from .stmt import StmtMixin


class Lowerer(ConstMixin, ExprMixin, StmtMixin, DeclMixin):
    def __init__(self, profile: Profile, include_dirs=()):
        self.profile = profile
        self.search = search_path(include_dirs)   # where includes are looked for
        self.include_misses: list[str] = []       # paths an include tried and did not find
        self.kernel = Scalar.for_profile(profile)
        self.isa = BY_NAME
        self.scopes = Scopes()
        self.registers: list = []
        self.inputs: list = []
        self.outputs: list = []
        self.body: list = []
        self.main_stmts: list[A.Stmt] = []
        self.modules: list[A.Module] = []
        self.neuron_name: tuple[str, Span] | None = None
        self.diags: list[Diagnostic] = []
        self._seen: set = set()
        self.include_stack: list[str] = []
        self.included: set[str] = set()
        self.nlabels = 0
        self.expansions = 0
        self.expanded: set[str] = set()
        self.side_effects: dict[str, bool] = {}
        self.stmt_stack: list[Span] = []         # spans of the statements being lowered
        self.stmt_of: dict[int, Span] = {}       # id(MInstr) -> its statement's span
        self.max_body = 8 * profile.program_words + 4096
        self.ra: RegAlloc | None = None

    # ---------------------------------------------------------------- plumbing
    def report(self, e: DiagnosticError) -> None:
        notes = [f"in inline fn '{f.fn}' expanded at {f.call_span}"
                 for f in reversed(self.scopes.frames) if f.fn and f.call_span]
        if len(notes) > 4:
            notes = notes[:3] + [f"... ({len(notes) - 3} more enclosing expansions)"]
        for d in e.diagnostics:
            key = (d.code, d.message, d.span)
            if key in self._seen:
                continue
            self._seen.add(key)
            if notes and d.span is not None:
                d.notes = list(d.notes) + notes
            self.diags.append(d)

    def emit(self, mnemonic: str, args: list, span: Span | None, flags=()) -> None:
        if len(self.body) > self.max_body:
            raise err("E0401", f"program too long: lowering stopped after {self.max_body} "
                               f"words; the {self.profile.name} profile allows "
                               f"{self.profile.program_words}", span,
                      "inline functions expanded at many calls multiply the program")
        mi = MInstr(mnemonic, list(args), span, tuple(flags))
        if self.stmt_stack:
            self.stmt_of[id(mi)] = self.stmt_stack[-1]
        self.body.append(mi)

    def new_label(self) -> str:
        self.nlabels += 1
        return f".L{self.nlabels}"

    def place(self, name: str, span: Span | None, user: bool = False) -> None:
        self.body.append(Label(name, span))

    def read_source(self, path: str, span: Span | None = None,
                    source: str | None = None) -> str:
        if source is None:
            try:
                data = read_regular(path, MAX_SOURCE_BYTES)
            except FileTooLarge:
                data = b" " * (MAX_SOURCE_BYTES + 1)       # reported just below
            except (OSError, ValueError) as e:
                code = "E0601" if span is not None else "E0100"
                reason = e.strerror if isinstance(e, OSError) and e.strerror else str(e)
                raise err(code, f"cannot read '{path}': {reason}", span) from None
            if len(data) > MAX_SOURCE_BYTES:
                raise err("E0105", f"source file '{path}' is larger than {MAX_SOURCE_BYTES} "
                                   f"bytes", span or Span(path, 1, 1))
            if data.startswith(b"\xef\xbb\xbf"):
                data = data[3:]
            try:
                text = data.decode("utf-8")
            except UnicodeDecodeError as e:
                SOURCES.add(path, data.decode("utf-8", "replace"))
                start = data.rfind(b"\n", 0, e.start) + 1
                line = data.count(b"\n", 0, e.start) + 1
                col = len(data[start:e.start].decode("utf-8", "replace")) + 1
                raise err("E0104", f"the file is not valid UTF-8: byte 0x{data[e.start]:02x} "
                                   f"at offset {e.start} cannot be decoded",
                          Span(path, line, col, line, col + 1),
                          "save the file as UTF-8") from None
        else:
            text = source
            if len(text) > MAX_SOURCE_BYTES:
                raise err("E0105", f"source '{path}' is larger than {MAX_SOURCE_BYTES} "
                                   f"characters", span or Span(path, 1, 1))
        text = text.replace("\r\n", "\n").replace("\r", "\n").lstrip("\ufeff")
        SOURCES.add(path, text)
        return text

    # ---------------------------------------------------------------- driver
    def run(self, path: str, source: str | None = None) -> LoweredProgram:
        text = self.read_source(path, None, source)
        mod = parse(text, path)
        self.modules.append(mod)
        self.include_stack.append(os.path.realpath(path))
        self.declare_items(mod)
        self.include_stack.pop()
        fns = {n for n, s in self.scopes.globals.items() if s.kind == "fn"}
        for m in self.modules:
            self.diags.extend(check_module(m, fns))
        self.ra = RegAlloc(self.profile, len(self.registers), self.raw_registers())
        self.lower_stmts(self.main_stmts)
        for sym in list(self.scopes.globals.values()):
            if sym.kind == "fn" and sym.name not in self.expanded:
                self.diags.extend(check_unexpanded_fn(sym.decl, self.scopes.globals,
                                                      ALL_BUILTINS, MNEMONICS))
        self.finish(path, text)
        if self.diags:
            seen, out = set(), []
            for d in self.diags:
                key = (d.code, d.message, d.span)
                if key not in seen:
                    seen.add(key)
                    out.append(d)
            out.sort(key=lambda d: (d.span is not None, d.span is not None and
                                    d.span.file != path, d.span.file if d.span else "",
                                    d.span.line if d.span else 0,
                                    d.span.col if d.span else 0))
            raise DiagnosticError(out)
        name = self.neuron_name[0] if self.neuron_name else \
            os.path.splitext(os.path.basename(path))[0]
        return LoweredProgram(name=name, path=path, registers=self.registers,
                              inputs=self.inputs, outputs=self.outputs, body=self.body,
                              span=Span(path, 1, 1))

    def raw_registers(self) -> set[int]:
        found: set[int] = set()

        def walk(node):
            if isinstance(node, (list, tuple)):
                for c in node:
                    walk(c)
                return
            if isinstance(node, A.Name) or isinstance(node, A.Assign):
                m = RAW_REG.match(node.id if isinstance(node, A.Name) else node.name)
                if m and self.scopes.globals.get(m.group(0)) is None:
                    found.add(int(m.group(1)))
            if isinstance(node, A.Node):
                for f in dataclasses.fields(node):
                    v = getattr(node, f.name)
                    if isinstance(v, (A.Node, list, tuple)):
                        walk(v)
        walk([m.items for m in self.modules])
        return found

    def finish(self, path: str, text: str) -> None:
        targeted = {a for it in self.body if isinstance(it, MInstr)
                    for a in it.args if isinstance(a, str)}
        self.body = [it for it in self.body if not (isinstance(it, Label) and
                                                    it.name.startswith(".") and
                                                    it.name not in targeted)]
        last = self.body[-1] if self.body else None
        if not (isinstance(last, MInstr) and last.mnemonic in ("end", "jmp")):
            nlines = max(1, text.rstrip("\n").count("\n") + 1)
            self.emit("end", [], Span(path, nlines, 1))
        self.diags.extend(check_labels(self.body))
        self.diags.extend(check_reachability(
            self.body, lambda mi: self.stmt_of.get(id(mi), mi.span)))
        instrs = [it for it in self.body if isinstance(it, MInstr)]
        name = self.neuron_name[0] if self.neuron_name else \
            os.path.splitext(os.path.basename(path))[0]
        first_over = instrs[self.profile.program_words].span \
            if len(instrs) > self.profile.program_words else None
        d = check_program_words(len(instrs), name, first_over or Span(path, 1, 1),
                                self.profile)
        if d is not None:
            self.diags.append(d)

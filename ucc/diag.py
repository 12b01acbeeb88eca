"""Diagnostics: ``path:line:col: error[CODE]: message``, the source line, a caret, notes.

Every user-facing problem in ucc is a :class:`Diagnostic` with a stable code
(documented in ``docs/diagnostics.md``).  Stages raise :class:`DiagnosticError` (or
collect diagnostics in a :class:`Reporter`); the CLI renders them as text or JSON and
exits 1.  Nothing a user writes may end in a Python traceback.
"""
from __future__ import annotations

import difflib
import json
import os
import stat
from dataclasses import asdict, dataclass, field
from typing import Iterable


@dataclass(frozen=True)
class Span:
    """A region of a source file; lines and columns are 1-based, end is exclusive."""
    file: str
    line: int
    col: int
    end_line: int | None = None
    end_col: int | None = None

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass
class Diagnostic:
    severity: str            # "error" | "warning"
    code: str                # stable, e.g. "E0201"
    message: str
    span: Span | None = None
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        d = asdict(self)
        if self.span is None:
            d["span"] = None
        return d


class DiagnosticError(Exception):
    """Raised by a stage that cannot continue; carries one or more diagnostics."""

    def __init__(self, diags: Diagnostic | Iterable[Diagnostic]):
        self.diagnostics = [diags] if isinstance(diags, Diagnostic) else list(diags)
        super().__init__("; ".join(d.message for d in self.diagnostics))

    def __reduce__(self):
        """Pickled with its diagnostics (a worker process's error reaches the parent
        intact), not with the joined message ``Exception`` would keep."""
        return (DiagnosticError, (self.diagnostics,))


def error(code: str, message: str, span: Span | None = None, *notes: str) -> DiagnosticError:
    return DiagnosticError(Diagnostic("error", code, message, span, [n for n in notes if n]))


class Reporter:
    """Collects diagnostics of one run; stages append, the CLI renders."""

    def __init__(self) -> None:
        self.diagnostics: list[Diagnostic] = []

    def add(self, d: Diagnostic) -> None:
        self.diagnostics.append(d)

    def error(self, code, message, span=None, *notes) -> None:
        self.add(Diagnostic("error", code, message, span, [n for n in notes if n]))

    def warning(self, code, message, span=None, *notes) -> None:
        self.add(Diagnostic("warning", code, message, span, [n for n in notes if n]))

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == "error"]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == "warning"]


def did_you_mean(name: str, candidates: Iterable[str], show=None,
                 cutoff: float = 0.6) -> str:
    """A 'did you mean' note for ``name`` among ``candidates``, or ''; each suggestion
    once, however often the candidates list it.  ``show(c)``, when given, is how a
    suggestion is written (a file name with its folder)."""
    close = difflib.get_close_matches(name, list(dict.fromkeys(candidates)), n=3,
                                      cutoff=cutoff)
    shown = list(dict.fromkeys(show(c) if show else c for c in close))
    if not shown:
        return ""
    return "did you mean " + " or ".join(f"'{c}'" for c in shown) + "?"


def python_error_text(e: Exception) -> str:
    """A Python error's message for a user, without Python's advice to the programmer
    (an integer of over 4,300 digits: "...; use sys.set_int_max_str_digits() to ...")."""
    return str(e).split("; use sys.")[0]


def did_you_mean_file(path: str | os.PathLike, shown_as: str | None = None) -> str:
    """A 'did you mean' note for a file that does not exist, or '': the files of its
    folder with its extension whose names are near its name, else the files with its
    name and another extension.  Suggestions are written in the folder of
    ``shown_as`` (the path as the user wrote it) or of ``path``."""
    folder, base = os.path.split(os.fspath(path))
    try:
        names = sorted(n for n in os.listdir(folder or ".")
                       if n != base and (base.startswith(".") or not n.startswith(".")))
    except (OSError, ValueError):
        return ""
    stem, ext = os.path.splitext(base)
    where = os.path.dirname(shown_as) if shown_as is not None else folder

    def show(n: str) -> str:
        return os.path.join(where, n)
    if not ext:
        return did_you_mean(base, names, show)
    stems = [os.path.splitext(n)[0] for n in names if os.path.splitext(n)[1] == ext]
    return did_you_mean(stem, stems, lambda s: show(s + ext)) or \
        did_you_mean(base, [n for n in names if os.path.splitext(n)[0] == stem], show, 0)


SOURCE_SHOW_MAX = 4 << 20     # bytes: larger files (or non-files) show no source line


class SourceCache:
    """Text of source files by path, for rendering the line under a span."""

    def __init__(self) -> None:
        self._text: dict[str, list[str]] = {}
        self._supplied: dict[tuple[str, int], str] = {}     # lines the files lack

    def add(self, path: str, text: str) -> None:
        self._text[path] = text.splitlines()

    def line(self, path: str, lineno: int) -> str | None:
        lines = self._text.get(path)
        if lines is None:
            lines = []
            try:          # a path from an object file may name a FIFO or /dev/zero
                st = os.stat(path)
                if stat.S_ISREG(st.st_mode) and st.st_size <= SOURCE_SHOW_MAX:
                    with open(path, encoding="utf-8", errors="replace") as f:
                        lines = f.read().splitlines()
            except (OSError, ValueError):
                pass
            self._text[path] = lines
        if 1 <= lineno <= len(lines):
            return lines[lineno - 1]
        return self._supplied.get((path, lineno))

    def supply(self, path: str, lineno: int, text: str) -> None:
        """Show ``text`` as line ``lineno`` of ``path`` where the file has no such line
        (an object's embedded source, when the source file is gone)."""
        if self.line(path, lineno) is None:
            self._supplied[(path, lineno)] = text


SOURCES = SourceCache()


def render(d: Diagnostic, sources: SourceCache = SOURCES) -> str:
    head = f"{d.severity}[{d.code}]: {d.message}"
    out = [f"{d.span}: {head}" if d.span else head]
    if d.span is not None:
        text = sources.line(d.span.file, d.span.line)
        if text is not None:
            text = text.expandtabs(1)
            if len(text) > 200:
                text = text[:200] + "…"
            start = max(d.span.col - 1, 0)
            width = 1
            if d.span.end_line == d.span.line and d.span.end_col:
                width = max(d.span.end_col - d.span.col, 1)
            width = max(1, min(width, max(len(text) - start, 1)))
            gutter = f"{d.span.line:>5} | "
            out.append(gutter + text)
            out.append(" " * (len(gutter) - 2) + "| " + " " * min(start, len(text)) + "^" * width)
    for n in d.notes:
        out.append(f"  = note: {n}")
    return "\n".join(out)


# the version of the JSON document of ``--format json`` (docs/diagnostics.md, "JSON
# output"): raised when a field changes meaning or goes away, not when one is added
JSON_VERSION = 1


def json_document(diags: Iterable[Diagnostic]) -> dict:
    """``{"version": 1, "diagnostics": [...]}``: each diagnostic's severity, code,
    message, span (file, line, col, end_line, end_col; or null) and notes."""
    return {"version": JSON_VERSION, "diagnostics": [d.to_dict() for d in diags]}


def render_all(diags: Iterable[Diagnostic], fmt: str = "text",
               sources: SourceCache = SOURCES) -> str:
    """Diagnostics as text (each with its source line), or as the JSON document."""
    diags = list(diags)
    if fmt == "json":
        return json.dumps(json_document(diags), indent=2)
    return "\n".join(render(d, sources) for d in diags)

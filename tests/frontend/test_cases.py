"""Tests as data: every tests/cases/ok_*.uc must compile, every err_*.uc must fail.

* ``// error[E0501]`` on a line: a diagnostic with that code must be reported on that
  line (``// error[E0501] col=7`` also pins the column, ``note="did you mean 'x'?"``
  wants a note of that diagnostic to contain the text).  The diagnostics reported in
  the file must be exactly the marked ones (no cascades).
* ``// = 0x18d3ffec`` (or several words) on a line of an ok_ file: the words assembled
  from that line must be exactly these.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from ucc.diag import DiagnosticError, render
from ucc.frontend import compile_file
from ucc.profile import default_profile

CASES = Path(__file__).resolve().parent.parent / "cases"
FILES = sorted(CASES.glob("ok_*.uc")) + sorted(CASES.glob("err_*.uc"))
ERR = re.compile(r'//.*?error\[(E\d{4})\](?:\s+col=(\d+))?(?:\s+note="([^"]*)")?')
WORDS = re.compile(r"//\s*=\s*(0x[0-9a-fA-F]+(?:[\s,]+0x[0-9a-fA-F]+)*)")


def expected_errors(path: Path) -> list[tuple[str, int, int | None, str | None]]:
    out = []
    for n, line in enumerate(path.read_text(encoding="utf-8", errors="replace")
                             .splitlines(), 1):
        for m in ERR.finditer(line):
            out.append((m.group(1), n, int(m.group(2)) if m.group(2) else None,
                        m.group(3)))
    return out


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_case(path: Path):
    prof = default_profile()
    if path.name.startswith("ok_"):
        try:
            obj = compile_file(str(path), prof)
        except DiagnosticError as e:
            pytest.fail("\n".join(render(d) for d in e.diagnostics))
        text = path.read_text(encoding="utf-8").splitlines()
        checked = 0
        for n, line in enumerate(text, 1):
            m = WORDS.search(line)
            if not m:
                continue
            want = [int(x, 16) for x in re.findall(r"0x[0-9a-fA-F]+", m.group(1))]
            got = [w for w, loc in zip(obj.words, obj.source_map)
                   if loc is not None and loc.file == str(path) and loc.line == n]
            assert [f"{w:#010x}" for w in got] == [f"{w:#010x}" for w in want], \
                f"{path.name}:{n}: {line.strip()}"
            checked += 1
        return
    want = expected_errors(path)
    assert want, f"{path.name} has no '// error[CODE]' marker"
    with pytest.raises(DiagnosticError) as ei:
        compile_file(str(path), prof)
    diags = ei.value.diagnostics
    for d in diags:
        render(d)                                     # rendering never fails
    got = [(d.code, d.span.line, d.span.col, d.notes) for d in diags
           if d.span is not None and d.span.file == str(path)]
    shown = "\n".join(render(d) for d in diags)
    for code, line, col, note in want:
        assert any(g[0] == code and g[1] == line and (col is None or g[2] == col) and
                   (note is None or any(note in n for n in g[3]))
                   for g in got), f"expected {code} at line {line}" + \
            (f" col {col}" if col else "") + (f" with note {note!r}" if note else "") + \
            f", got:\n{shown}"
    for g in got:
        assert any(g[0] == c and g[1] == ln for c, ln, _, _ in want), \
            f"unexpected {g[0]} at line {g[1]}:\n{shown}"
    assert not [d for d in diags if d.code == "E0001"], shown

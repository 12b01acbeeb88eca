"""The diagnostic code registry, docs/diagnostics.md and the err_ corpus agree."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from ucc.check.codes import CODES
from ucc.diag import DiagnosticError
from ucc.frontend import lower_file
from ucc.lower.program import MAX_SOURCE_BYTES
from ucc.profile import default_profile

ROOT = Path(__file__).resolve().parents[2]
# codes that no test program can trigger (tested below instead)
NOT_IN_CORPUS = {"E0001": "internal error", "E0100": "unreadable file",
                 "E0105": "huge file"}
OWN = [ROOT / "ucc" / "frontend.py", *(ROOT / "ucc" / d for d in ("check", "lower", "syntax"))]


def _sources():
    for p in OWN:
        yield from ([p] if p.is_file() else sorted(p.rglob("*.py")))


def test_every_code_is_documented():
    doc = (ROOT / "docs" / "diagnostics.md").read_text(encoding="utf-8")
    documented = set(re.findall(r"^### (E\d{4})", doc, re.M))
    assert documented == set(CODES)


def test_every_code_has_an_err_case():
    corpus = set()
    for f in (ROOT / "tests" / "cases").glob("err_*.uc"):
        corpus |= set(re.findall(r"error\[(E\d{4})\]",
                                 f.read_text(encoding="utf-8", errors="replace")))
    missing = set(CODES) - corpus - set(NOT_IN_CORPUS)
    assert not missing, sorted(missing)
    assert corpus <= set(CODES), sorted(corpus - set(CODES))


def test_every_code_used_is_registered():
    used = set()
    for p in _sources():
        used |= set(re.findall(r'"(E0\d{3})"', p.read_text(encoding="utf-8")))
    assert used <= set(CODES), sorted(used - set(CODES))


def _codes(path, source=None):
    with pytest.raises(DiagnosticError) as ei:
        lower_file(str(path), default_profile(), source)
    return [d.code for d in ei.value.diagnostics]


def test_e0100_unreadable(tmp_path):
    assert _codes(tmp_path / "missing.uc") == ["E0100"]
    assert _codes(tmp_path) == ["E0100"]                  # a directory


def test_e0105_huge(tmp_path):
    big = tmp_path / "big.uc"
    big.write_text("// " + "x" * MAX_SOURCE_BYTES + "\n")
    assert _codes(big) == ["E0105"]
    assert _codes(tmp_path / "s.uc", "end\n" * (MAX_SOURCE_BYTES // 4 + 1)) == ["E0105"]


EXAMPLE = re.compile(r"^### (E\d{4})(?:(?!^### ).)*?Example \(`tests/cases/([^`]+)`\):"
                     r"\n\n```\n(.*?)\n```", re.M | re.S)


def _render_example(code: str, name: str) -> str:
    from ucc.diag import render
    try:
        lower_file(str(ROOT / "tests" / "cases" / name), default_profile())
    except DiagnosticError as e:
        d = next(d for d in e.diagnostics if d.code == code)
        return render(d).replace(str(ROOT) + "/", "")
    raise AssertionError(f"{name} compiles")


def test_documented_examples_are_current():
    """Each 'Example (tests/cases/...)' block is what the compiler prints today.
    UCC_UPDATE_DOCS=1 rewrites the blocks."""
    import os
    path = ROOT / "docs" / "diagnostics.md"
    doc = path.read_text(encoding="utf-8")
    found = EXAMPLE.findall(doc)
    assert len(found) >= len(CODES) - len(NOT_IN_CORPUS)
    if os.environ.get("UCC_UPDATE_DOCS"):
        def sub(m):
            new = _render_example(m.group(1), m.group(2))
            return m.group(0).replace(m.group(3), new)
        path.write_text(EXAMPLE.sub(sub, doc), encoding="utf-8")
        return
    for code, name, block in found:
        assert _render_example(code, name) == block, f"{code} in docs/diagnostics.md"

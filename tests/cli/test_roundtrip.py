"""Every program under programs/ that declares a neuron compiles, lints clean, and
round-trips compile -> disasm -> compile to identical words (wabt's roundtrip habit)."""
import re

import pytest

from tests.support.golden import ROOT
from ucc.backend.disasm import disassemble
from ucc.diag import SOURCES
from ucc.lint import lint_program
from ucc.profile import default_profile

frontend = pytest.importorskip("ucc.frontend")

PROGRAMS = sorted(p for p in (ROOT / "programs").rglob("*.uc")
                  if re.search(r"^\s*neuron\s+\w+", p.read_text(), re.M))
P = default_profile()


def layout(obj):
    return ([(r.name, r.index, r.kind, r.lo, r.hi, r.init) for r in obj.registers
             if r.kind in ("state", "param")],
            [(q.name, q.index) for q in obj.inputs], [(q.name, q.index) for q in obj.outputs])


IDS = [str(p.relative_to(ROOT)) for p in PROGRAMS]


@pytest.mark.parametrize("path", PROGRAMS, ids=IDS)
def test_program_lints_clean(path):
    prog = frontend.lower_file(str(path), P)
    warnings = [f"{d.span}: {d.code}: {d.message}" for d in lint_program(prog, P)]
    assert warnings == [], "ucc lint must be clean on every program under programs/"


@pytest.mark.parametrize("annotate", [False, True], ids=["plain", "annotated"])
@pytest.mark.parametrize("path", PROGRAMS, ids=IDS)
def test_program_roundtrips(path, annotate, tmp_path):
    obj = frontend.compile_file(str(path), P)
    text = disassemble(obj, P, str(path), annotate=annotate)
    again_path = tmp_path / (path.stem + ".dis.uc")
    again_path.write_text(text)
    SOURCES.add(str(again_path), text)
    again = frontend.compile_file(str(again_path), P, source=text)
    assert again.words == obj.words, text
    assert layout(again) == layout(obj)


def test_there_are_programs():
    assert {p.name for p in PROGRAMS} >= {"relay.uc", "gate.uc"}

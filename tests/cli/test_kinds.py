"""A file of the wrong kind for a command: one line, E0916 (ucc.cli.kinds)."""
from __future__ import annotations

import json

import pytest

from tests.support.golden import run_cli
from ucc.cli.kinds import file_kind, wrong_kind

UCX = json.dumps({"format": "ucx/1", "name": "x", "words": []})
POLICY = json.dumps({"format": "ucc-policy/1", "q": []})


@pytest.mark.parametrize("name, text, kind", [
    ("a.uc", "state x = 0\n", "source"),
    ("a.ucx", UCX, "object"),
    ("a.uc", UCX, "object"),                 # the content decides over the name
    ("a.json", UCX, "object"),
    ("a.json", POLICY, "policy"),
    ("net.yaml", "steps: 1\n", "network"),
    ("net", "populations:\n  A: {program: a.uc, size: 1}\n", "network"),
    ("chip", "name = 'x'\n[public]\nstate_bits = 24\n", "profile"),
    ("prog", "// a program\nin drive\nstate x = 0\n", "source"),
    ("notes.txt", "hello\n", None),
])
def test_file_kind(tmp_path, name, text, kind):
    p = tmp_path / name
    p.write_text(text)
    assert file_kind(p) == kind


def test_file_kind_of_nothing(tmp_path):
    assert file_kind(tmp_path / "missing.uc") is None
    assert file_kind(tmp_path) is None


def test_wrong_kind_says_which_command(tmp_path):
    p = tmp_path / "x.ucx"
    p.write_text(UCX)
    assert wrong_kind(str(p), "disasm", ("object",)) is None
    msg = wrong_kind(str(p), "compile", ("source",))
    assert msg == (f"{p} is a ucc object (.ucx: compiled microcode); `ucc compile` takes "
                   f"a .uc source — did you mean 'ucc disasm {p}'?")


@pytest.mark.parametrize("argv, name, text, says", [
    (["compile"], "x.ucx", UCX, "did you mean 'ucc disasm"),
    (["compile"], "net.yaml", "populations: {}\n", "did you mean 'ucc run"),
    (["run"], "p.uc", "state x = 0\n", "compile it with 'ucc compile"),
    (["map"], "x.ucx", UCX, "name it in a network file"),
    (["disasm"], "p.uc", "state x = 0\n", "did you mean 'ucc compile"),
    (["lint"], "q.json", POLICY, "did you mean 'ucc eval"),
])
def test_commands_refuse_a_wrong_kind_in_one_line(tmp_path, argv, name, text, says):
    p = tmp_path / name
    p.write_text(text)
    r = run_cli(argv + [str(p)])
    assert r.exit_code == 1
    errors = [ln for ln in r.output.splitlines() if "error[" in ln]
    assert len(errors) == 1 and errors[0].startswith("error[E0916]: ") and says in errors[0], \
        r.output
    assert "Traceback" not in r.output and "unexpected" not in r.output

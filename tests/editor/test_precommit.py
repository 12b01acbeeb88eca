"""The hooks of .pre-commit-hooks.yaml: each runs a real ucc command on .uc files, and
each exits 0 on a clean program and 1 on one it must stop (pre-commit runs the entry
with the staged file names appended)."""
from __future__ import annotations

import shlex

import yaml

from tests.support.golden import ROOT, run_cli

HOOKS = {h["id"]: h for h in yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())}


def run(hook: str, *files: str):
    argv = shlex.split(HOOKS[hook]["entry"])
    assert argv[0] == "ucc"
    return run_cli(argv[1:] + list(files))


def test_the_hooks_offered():
    assert set(HOOKS) == {"ucc-lint", "ucc-fmt-check", "ucc-fmt"}
    for h in HOOKS.values():
        assert h["language"] == "python" and h["files"] == r"\.uc$", h


def test_each_hook_passes_a_clean_program_and_stops_a_bad_one(tmp_path):
    clean = tmp_path / "clean.uc"
    clean.write_text("in p\nout o\nsend(o, p)\n")
    messy = tmp_path / "messy.uc"
    messy.write_text("in p\nout o\nsend(o,p)\n")
    broken = tmp_path / "broken.uc"
    broken.write_text("in p\nsend(o, p)\n")
    assert run("ucc-lint", str(clean)).exit_code == 0
    assert run("ucc-lint", str(broken)).exit_code == 1
    assert run("ucc-fmt-check", str(clean)).exit_code == 0
    assert run("ucc-fmt-check", str(messy)).exit_code == 1
    assert run("ucc-fmt", str(messy)).exit_code == 0
    assert messy.read_text() == clean.read_text()

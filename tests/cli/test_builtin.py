"""Built-in networks and programs by name, from any folder (ucc.builtin): an existing
path wins, else ``qlearn``, ``qlearn.yaml`` or ``programs/qlearn.yaml`` is the built-in;
``ucc list`` shows them, ``ucc list --path`` says where one is."""
from __future__ import annotations

import shutil

import pytest
from click.testing import CliRunner

from tests.support.golden import ROOT

PROGRAMS = ROOT / "programs"


def ucc_in(folder, *argv: str, input: str | None = None):
    """``ucc argv`` in-process with ``folder`` as the working directory."""
    import os

    from ucc.cli import main
    old = os.getcwd()
    os.chdir(folder)
    try:
        return CliRunner().invoke(main, list(argv), input=input, prog_name="ucc",
                                  env={"COLUMNS": "88", "UCC_TRACEBACK": ""})
    finally:
        os.chdir(old)


@pytest.mark.parametrize("name", ["ring_relay", "ring_relay.yaml", "programs/ring_relay.yaml"])
def test_run_a_builtin_by_name_from_another_folder(tmp_path, name):
    r = ucc_in(tmp_path, "run", name, "--steps", "9", "--engine", "batched")
    assert r.exit_code == 0, r.output
    assert r.stdout.startswith(f"ran {PROGRAMS / 'ring_relay.yaml'}: 9 steps")
    assert list(tmp_path.iterdir()) == []


def test_an_existing_path_wins(tmp_path):
    for f in ("ring_relay.yaml", "gate.uc", "relay.uc"):
        shutil.copy(PROGRAMS / f, tmp_path / f)
    r = ucc_in(tmp_path, "run", "ring_relay.yaml", "--steps", "9", "--engine", "batched")
    assert r.exit_code == 0 and r.stdout.startswith("ran ring_relay.yaml: 9 steps"), r.output
    r = ucc_in(tmp_path, "run", "ring_relay", "--steps", "9", "--engine", "batched")
    assert r.stdout.startswith(f"ran {PROGRAMS}/ring_relay.yaml"), r.output


def test_the_readme_command_still_runs_the_checkouts_file():
    r = ucc_in(ROOT, "run", "programs/ring_relay.yaml", "--steps", "9", "--engine", "batched")
    assert r.stdout.startswith("ran programs/ring_relay.yaml: 9 steps"), r.output


def test_map_lint_and_infer_by_name(tmp_path):
    r = ucc_in(tmp_path, "map", "ring_relay")
    assert r.exit_code == 0 and "18 neurons in 2 populations" in r.stdout, r.output
    r = ucc_in(tmp_path, "lint", "ring_relay", "gate.uc")
    assert r.exit_code == 0 and "lint: 2 files, 0 errors" in r.stderr, r.output
    r = ucc_in(tmp_path, "run", "qlearn-infer", "--policy", str(tmp_path / "none.json"))
    assert r.exit_code == 1 and "none.json" in r.stderr      # found the network, then the policy


def test_compile_a_builtin_program_writes_here(tmp_path):
    r = ucc_in(tmp_path, "compile", "gate.uc")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "gate.ucx").is_file() and not (PROGRAMS / "gate.ucx").exists()
    r = ucc_in(tmp_path, "compile", "demo/lcg.uc", "--emit", "words")
    assert r.exit_code == 0 and r.stdout.count("\n") > 3, r.output


def test_unknown_names_get_a_did_you_mean(tmp_path):
    r = ucc_in(tmp_path, "run", "qlern")
    assert r.exit_code == 1
    assert r.stderr.splitlines() == [
        "error[E0910]: qlern: no such file, nor a built-in network",
        "  = note: did you mean 'qlearn' or 'qlearn-plus'?",
        "  = note: `ucc list` shows the built-in networks and programs"]
    r = ucc_in(tmp_path, "run", str(tmp_path / "qlearn.yaml"))      # a path: no built-in
    assert r.exit_code == 1 and "nor a built-in" not in r.stderr
    (tmp_path / "mynet.yaml").write_text("populations: {}\n")
    r = ucc_in(tmp_path, "run", "mynte.yaml")                         # a near file first
    assert "did you mean 'mynet.yaml'?" in r.stderr


def test_experiment_network_by_name(tmp_path):
    from ucc.experiment.runner import ExperimentError, resolve_network
    assert resolve_network("programs/qlearn.yaml") == str(PROGRAMS / "qlearn.yaml")
    assert resolve_network("qlearn-tuned") == str(PROGRAMS / "qlearn-tuned.yaml")
    with pytest.raises(ExperimentError, match="--network qlern: no such file.*did you "
                                              "mean 'qlearn'"):
        resolve_network("qlern")


def test_list(tmp_path):
    r = ucc_in(tmp_path, "list")
    assert r.exit_code == 0, r.output
    out = r.stdout
    for head in ("built-in networks", "built-in programs", "the standard library",
                 "templates", "chip profiles"):
        assert head in out
    assert "  qlearn              on-chip tabular Q-learning of CartPole (train)\n" in out
    assert "  demo/lcg.uc " in out and "  loihi2\n" in out
    assert all(len(line) <= 88 for line in out.splitlines())
    r = ucc_in(tmp_path, "list", "networks")
    assert "built-in programs" not in r.stdout and "ring_relay" in r.stdout


def test_list_path(tmp_path):
    r = ucc_in(tmp_path, "list", "--path", "qlearn")
    assert r.exit_code == 0 and r.stdout == f"{PROGRAMS / 'qlearn.yaml'}\n"
    r = ucc_in(ROOT, "list", "--path", "gate.uc")
    assert r.stdout == "programs/gate.uc\n"                 # relative below the folder
    r = ucc_in(tmp_path, "list", "--path", "gat.uc")
    assert r.exit_code == 1 and "did you mean 'gate'?" in r.stderr


def test_the_data_folders_and_a_broken_install(monkeypatch, tmp_path):
    import ucc.builtin as b
    from ucc.diag import DiagnosticError
    assert not b.installed()                                  # a checkout
    assert b.data_dir("programs") == PROGRAMS and b.doc_path("isa.md") == ROOT / "docs" / "isa.md"
    monkeypatch.setattr(b, "files", lambda pkg: tmp_path / "site" / "ucc")
    with pytest.raises(DiagnosticError, match="programs/ folder is missing.*incomplete"):
        b.data_dir("programs")

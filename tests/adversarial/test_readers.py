"""Every file kind ucc reads, replaced by a FIFO, a folder or an endless device, ends in
a diagnostic at once: never a hang, never an unbounded read, never E0999."""
from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest
from click.testing import CliRunner

from tests.support.limits import deadline
from ucc.cli import main

ROOT = Path(__file__).resolve().parents[2]


def _zero(path: Path) -> bool:
    try:
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 5))     # a /dev/zero
        return True
    except (PermissionError, OSError):
        return False


SPECIALS = ("fifo", "folder", "zero")


def make_special(path: Path, kind: str) -> None:
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        path.mkdir()
    elif not _zero(path):
        pytest.skip("mknod needs root")


# command line (with {f} the special file) for each file kind
COMMANDS = {
    "source": ("x.uc", ["compile", "{f}"]),
    "lint": ("x.uc", ["lint", "{f}"]),
    "object": ("x.ucx", ["disasm", "{f}"]),
    "network": ("net.yaml", ["run", "{f}", "--steps", "1"]),
    "policy": ("p.json", ["eval", "{f}", "--trials", "1"]),
    "chip": ("chip.toml", ["compile", str(ROOT / "programs" / "gate.uc"), "--chip", "{f}",
                           "-o", "-"]),
    "agents.csv": ("agents.csv", ["report", "{d}", "--no-figures"]),
}


@pytest.mark.parametrize("special", SPECIALS)
@pytest.mark.parametrize("kind", COMMANDS)
def test_special_files_end_in_a_diagnostic(tmp_path, kind, special):
    name, argv = COMMANDS[kind]
    f = tmp_path / name
    make_special(f, special)
    argv = [a.format(f=f, d=tmp_path) for a in argv]
    with deadline(10):
        r = CliRunner().invoke(main, argv)
    assert r.exit_code == 1, r.output
    assert "error[" in r.output and "E0999" not in r.output, r.output


@pytest.mark.parametrize("special", SPECIALS)
def test_a_program_named_by_a_network_may_be_special_too(tmp_path, special):
    make_special(tmp_path / "p.uc", special)
    (tmp_path / "net.yaml").write_text("populations:\n  A: {program: p.uc, size: 1}\n")
    with deadline(10):
        r = CliRunner().invoke(main, ["run", str(tmp_path / "net.yaml"), "--steps", "1"])
    assert r.exit_code == 1 and "E0999" not in r.output, r.output


@pytest.mark.parametrize("special", SPECIALS)
def test_an_experiment_record_that_is_special(tmp_path, special):
    out = tmp_path / "exp"
    out.mkdir()
    make_special(out / "experiment.json", special)
    with deadline(10):
        r = CliRunner().invoke(main, ["experiment", "--out", str(out), "--platform", "cpu",
                                      "--agents", "1", "--budgets", "100", "--trials", "1",
                                      "--workers", "1"])
    assert r.exit_code == 1 and "E0930" in r.output, r.output


@pytest.mark.parametrize("special", SPECIALS)
def test_an_experiment_network_that_is_special(tmp_path, special):
    make_special(tmp_path / "net.yaml", special)
    with deadline(10):
        r = CliRunner().invoke(main, ["experiment", "--out", str(tmp_path / "exp"),
                                      "--platform", "vm", "--agents", "1", "--budgets", "100",
                                      "--network", str(tmp_path / "net.yaml")])
    assert r.exit_code == 1 and "E0999" not in r.output, r.output
    assert not (tmp_path / "exp").exists()

"""ucc.boot: with PYTHONDONTWRITEBYTECODE the command keeps bytecode in $UCC_CACHE/pyc."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _run(tmp_path: Path, *args: str, **env: str) -> subprocess.CompletedProcess:
    e = {k: v for k, v in os.environ.items() if k != "PYTHONPYCACHEPREFIX"}
    e.update(UCC_CACHE=str(tmp_path), PYTHONDONTWRITEBYTECODE="1", **env)
    return subprocess.run([sys.executable, *args], cwd=ROOT, env=e, capture_output=True,
                          text=True, check=True)


def _pycs(tmp_path: Path) -> list[str]:
    return sorted(p.name for p in (tmp_path / "pyc").rglob("*.pyc"))


def test_console_script_keeps_bytecode_in_the_cache(tmp_path):
    code = "import sys; sys.argv = ['ucc', '--help']; from ucc.boot import main; main()"
    r = _run(tmp_path, "-c", code)
    assert "Usage" in r.stdout
    pycs = [p.relative_to(tmp_path).as_posix() for p in (tmp_path / "pyc").rglob("*.pyc")]
    assert any("/ucc/cli/__init__." in p for p in pycs), pycs


def test_python_m_ucc_cli_keeps_bytecode_in_the_cache(tmp_path):
    _run(tmp_path, "-m", "ucc.cli", "--help")
    assert any(n.startswith("diag.") for n in _pycs(tmp_path))


def test_switch_off_writes_nothing(tmp_path):
    _run(tmp_path, "-m", "ucc.cli", "--help", UCC_PYCACHE="off")
    assert not (tmp_path / "pyc").exists()


def test_importing_ucc_as_a_library_changes_nothing(tmp_path):
    r = _run(tmp_path, "-c", "import sys, ucc.cli; print(sys.dont_write_bytecode, "
                             "sys.pycache_prefix)")
    assert r.stdout.split() == ["True", "None"]
    assert not (tmp_path / "pyc").exists()


def test_a_users_own_prefix_is_kept(tmp_path):
    mine = tmp_path / "mine"
    _run(tmp_path, "-m", "ucc.cli", "--help", PYTHONPYCACHEPREFIX=str(mine))
    assert not (tmp_path / "pyc").exists()
    assert not any(mine.rglob("*.pyc"))      # PYTHONDONTWRITEBYTECODE still rules there

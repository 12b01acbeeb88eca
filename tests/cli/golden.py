"""Golden-output helper for CLI tests (wabt's ``run-tests.py -r`` habit).

``run_golden(request, name, argv)`` runs ``ucc argv`` in the repository root and compares
its stdout, stderr and exit status with ``tests/golden/<name>.txt``; ``pytest
--update-golden`` rewrites the file instead.
"""
from __future__ import annotations

import os
import shlex
from pathlib import Path

from click.testing import CliRunner

from ucc.cli import main

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden"


def run_cli(argv: list[str], input: str | None = None):
    runner = CliRunner()
    old = os.getcwd()
    os.chdir(ROOT)
    try:
        return runner.invoke(main, argv, input=input, prog_name="ucc",
                             env={"COLUMNS": "88", "UCC_TRACEBACK": ""})
    finally:
        os.chdir(old)


def transcript(argv: list[str], result) -> str:
    return (f"$ ucc {shlex.join(argv)}\n--- exit {result.exit_code}\n"
            f"--- stdout\n{result.stdout}--- stderr\n{result.stderr}")


def run_golden(request, name: str, argv: list[str]) -> str:
    result = run_cli(argv)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    got = transcript(argv, result)
    path = GOLDEN / f"{name}.txt"
    if request.config.getoption("--update-golden"):
        GOLDEN.mkdir(parents=True, exist_ok=True)
        path.write_text(got, encoding="utf-8")
        return got
    assert path.exists(), f"{path} missing: run pytest --update-golden"
    want = path.read_text(encoding="utf-8")
    assert got == want, f"{path.name} differs; rerun with --update-golden if intended"
    return got

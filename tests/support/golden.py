"""Golden transcripts of the ``ucc`` command (wabt's ``run-tests.py`` habit), and
:func:`run_cli`, which runs ``ucc`` in-process the way they do.

A transcript ``tests/golden/<name>.txt`` carries its own command line::

    $ ucc compile programs/gate.uc --chip loihi3
    # exit: 1
    --- stderr
    error[E0912]: loihi3: no such chip profile (built in: loihi2)

* line 1: ``$ ucc ARGS``, the arguments in shell syntax (``shlex``);
* ``# exit: N`` when the exit status is not 0;
* then the expected stdout, verbatim;
* then, when the command wrote to stderr, a line ``--- stderr`` and the expected stderr.

An output that does not end in a newline is followed by a line ``\\ no newline``.

The command runs with the repository root as the working directory (paths in the
command line and in the output are relative to it), ``COLUMNS=88`` (click's help
layout) and ``UCC_TRACEBACK`` unset.  ``pytest --update-golden`` rewrites every
transcript from the current outputs and keeps its command line; a new golden is a file
holding only its command line, filled in by ``--update-golden``.
"""
from __future__ import annotations

import difflib
import os
import shlex
from pathlib import Path

from click.testing import CliRunner

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden"
PROMPT = "$ ucc"
NO_NEWLINE = "\\ no newline\n"


def run_cli(argv: list[str], input: str | None = None):
    """``ucc argv`` in-process (click's CliRunner), in the repository root."""
    from ucc.cli import main
    runner = CliRunner()
    old = os.getcwd()
    os.chdir(ROOT)
    try:
        return runner.invoke(main, argv, input=input, prog_name="ucc",
                             env={"COLUMNS": "88", "UCC_TRACEBACK": ""})
    finally:
        os.chdir(old)


def goldens() -> list[Path]:
    """Every transcript of tests/golden/, by name."""
    return sorted(GOLDEN.glob("*.txt"))


def command_line(path: Path) -> str:
    """A transcript's first line, ``$ ucc ARGS`` (checked)."""
    first = path.read_text(encoding="utf-8").split("\n", 1)[0]
    if not (first == PROMPT or first.startswith(PROMPT + " ")):
        raise ValueError(f"{path}: the first line must be the command, '{PROMPT} ARGS'; "
                         f"got {first!r}")
    return first


def argv_of(line: str) -> list[str]:
    return shlex.split(line[len(PROMPT):])


def _block(text: str) -> str:
    return text if not text or text.endswith("\n") else text + "\n" + NO_NEWLINE


def transcript(line: str, result) -> str:
    """The transcript of ``result`` (a CliRunner result) under command line ``line``."""
    out = line + "\n"
    if result.exit_code:
        out += f"# exit: {result.exit_code}\n"
    out += _block(result.stdout)
    if result.stderr:
        out += "--- stderr\n" + _block(result.stderr)
    return out


def run_golden(request, path: Path) -> str:
    """Run the command of transcript ``path`` and compare; with ``--update-golden``,
    rewrite its output instead (the command line stays)."""
    line = command_line(path)
    result = run_cli(argv_of(line))
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    got = transcript(line, result)
    if request.config.getoption("--update-golden"):
        path.write_text(got, encoding="utf-8")
        return got
    want = path.read_text(encoding="utf-8")
    if got != want:
        name = str(path.relative_to(ROOT))
        diff = "".join(difflib.unified_diff(want.splitlines(True), got.splitlines(True),
                                            name, "now"))
        raise AssertionError(f"{name} differs (rerun with pytest --update-golden if "
                             f"intended):\n{diff}")
    return got

"""Every example of docs/tutorial.md runs: ```uc blocks are files (first line
``// file: NAME``) written into one scratch folder, ```console blocks are ``$ ucc ...``
commands run there in order, each followed by its expected output (``...`` on a line
of its own skips any number of lines)."""
import os
import re
import shlex

import pytest
from click.testing import CliRunner

from golden import ROOT
from ucc.cli import main

pytest.importorskip("ucc.frontend")

TUTORIAL = ROOT / "docs" / "tutorial.md"
BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)


def blocks():
    return [(m.group(1), m.group(2)) for m in BLOCK.finditer(TUTORIAL.read_text())]


def matches(expected: list[str], got: list[str]) -> bool:
    if not expected:
        return not got
    if expected[0] == "...":
        return any(matches(expected[1:], got[i:]) for i in range(len(got) + 1))
    return bool(got) and got[0].rstrip() == expected[0].rstrip() and \
        matches(expected[1:], got[1:])


def commands(text: str):
    cmd, out = None, []
    for line in text.splitlines():
        if line.startswith("$ "):
            if cmd is not None:
                yield cmd, out
            cmd, out = line[2:], []
        else:
            out.append(line)
    if cmd is not None:
        yield cmd, out


def test_tutorial_examples(tmp_path):
    runner = CliRunner()
    old = os.getcwd()
    os.chdir(tmp_path)
    ran = 0
    try:
        for lang, text in blocks():
            if lang == "uc":
                first = text.splitlines()[0]
                m = re.match(r"// file: (\S+)", first)
                assert m, f"a ```uc block must start with '// file: NAME': {first!r}"
                (tmp_path / m.group(1)).write_text(text)
            elif lang == "console":
                for cmd, expected in commands(text):
                    argv = shlex.split(cmd)
                    assert argv[0] == "ucc", cmd
                    r = runner.invoke(main, argv[1:], prog_name="ucc",
                                      env={"COLUMNS": "88"})
                    assert not (r.exception and not isinstance(r.exception, SystemExit)), \
                        (cmd, r.exception)
                    got = r.output.splitlines()
                    assert matches(expected, got), \
                        f"$ {cmd}\n--- expected\n" + "\n".join(expected) + \
                        "\n--- got\n" + r.output
                    ran += 1
    finally:
        os.chdir(old)
    assert ran >= 5

"""Every example of docs/tutorial.md runs, in order, in one scratch folder.

* ```uc and ```toml blocks are files, named by their first line (``// NAME.uc: ...``,
  ``# NAME.toml: ...``).  A block naming a file that a *command* created (``ucc new``)
  must equal that file; otherwise the block is written.
* ```console blocks are ``$ ucc ...`` commands, each followed by its expected output
  (stdout and stderr); ``...`` on a line of its own skips any number of lines.
"""
import os
import re
import shlex

import pytest
from click.testing import CliRunner

from tests.support.golden import ROOT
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
    written: set[str] = set()
    try:
        for lang, text in blocks():
            if lang in ("uc", "toml"):
                first = text.splitlines()[0]
                m = re.match(r"(?://|#) ([\w.-]+\.(?:uc|toml))\b", first)
                assert m, f"a ```{lang} block must start with a comment naming its file: " \
                          f"{first!r}"
                f = tmp_path / m.group(1)
                if f.exists() and m.group(1) not in written:
                    assert f.read_text() == text, f"{f.name} differs from the tutorial"
                else:
                    f.write_text(text)
                    written.add(m.group(1))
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

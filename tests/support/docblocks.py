"""Run the examples of a Markdown page, in order, in one scratch folder (test helper).

* ```uc, ```yaml and ```toml blocks are files, named by their first line
  (``// NAME.uc: ...``, ``# NAME.yaml: ...``).  A block naming a file that a *command*
  created (``ucc new``) must equal that file; otherwise the block is written.
* ```console blocks are ``$ ucc ...`` commands, each followed by its expected output
  (stdout and stderr); ``...`` on a line of its own skips any number of lines, and a
  line ending in `` ...`` matches any line that starts with the rest.
* ```python blocks run in one namespace shared by the page's python blocks.
"""
from __future__ import annotations

import os
import re
import shlex
from pathlib import Path

from click.testing import CliRunner

from ucc.cli import main

BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)
FILES = ("uc", "toml", "yaml")


def blocks(page: Path) -> list[tuple[str, str]]:
    return [(m.group(1), m.group(2)) for m in BLOCK.finditer(page.read_text())]


def matches(expected: list[str], got: list[str]) -> bool:
    if not expected:
        return not got
    if expected[0] == "...":
        return any(matches(expected[1:], got[i:]) for i in range(len(got) + 1))
    want, line = expected[0].rstrip(), got[0].rstrip() if got else None
    same = line is not None and (line == want or want.endswith(" ...") and
                                 line.startswith(want[:-3]))
    return same and matches(expected[1:], got[1:])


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


def run_page(page: Path, folder: Path) -> tuple[int, list[Path]]:
    """Run every block of ``page`` in ``folder``: (commands run, files written)."""
    runner = CliRunner()
    old = os.getcwd()
    os.chdir(folder)
    ran = 0
    written: dict[str, Path] = {}
    namespace: dict = {"__name__": "__docs__"}
    try:
        for lang, text in blocks(page):
            if lang in FILES:
                first = text.splitlines()[0]
                m = re.match(r"(?://|#) ([\w.-]+\.(?:uc|toml|yaml))\b", first)
                assert m, f"a ```{lang} block must start with a comment naming its file: " \
                          f"{first!r}"
                f = folder / m.group(1)
                if f.exists() and m.group(1) not in written:
                    assert f.read_text() == text, f"{f.name} differs from {page.name}"
                else:
                    f.write_text(text)
                    written[m.group(1)] = f
            elif lang == "python":
                exec(compile(text, f"{page.name} (python block)", "exec"), namespace)
                ran += 1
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
    return ran, list(written.values())

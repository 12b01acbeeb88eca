"""docs/stdlib.md: its commands give the output shown, each of its programs compiles,
lints clean and runs, and each library file has an example there."""
from __future__ import annotations

import re

import pytest

from tests.support.docblocks import run_page
from tests.support.golden import ROOT
from tests.support.harness import Neuron
from ucc.frontend import lower_file
from ucc.library import library_names
from ucc.lint import lint_program
from ucc.profile import default_profile

PAGE = ROOT / "docs" / "stdlib.md"


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    ran, files = run_page(PAGE, tmp_path_factory.mktemp("stdlib"))
    assert ran >= 3
    return files


def test_examples_compile_lint_clean_and_run(written):
    p = default_profile()
    programs = [f for f in written if f.suffix == ".uc"]
    assert len(programs) >= 8
    for f in programs:
        prog = lower_file(str(f), p)
        assert lint_program(prog, p) == [], f.name
        n = Neuron(str(f))
        sent = 0
        for _ in range(100):
            sent += sum(int(v.any()) for k, v in n.step().items() if k.endswith("?"))
        if f.name not in ("pendulum.uc", "lif_pair.uc", "ring.uc"):   # need an input
            assert sent, f"{f.name} sent nothing in 100 steps"


def test_every_library_file_has_an_example():
    text = PAGE.read_text()
    for name in library_names():
        assert re.search(rf"^#+ .*`{re.escape(name)}`", text, re.M), name
        assert f"include <{name}>" in text, name

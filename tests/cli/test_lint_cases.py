"""Lint corpus: every tests/cli/lint_cases/*.uc carries its expected warnings inline
(``// warning[W0401]`` on the line the warning points at); clean_*.uc expect none.
One parametrizer checks them all, and every lint code has a case."""
import re

import pytest

from tests.support.golden import ROOT
from ucc.lint import CODES, lint_program
from ucc.profile import default_profile

frontend = pytest.importorskip("ucc.frontend")
CASES = sorted((ROOT / "tests" / "cli" / "lint_cases").glob("*.uc"))
MARK = re.compile(r"warning\[(W\d{4})\]")


def expected(path):
    return sorted((n, code) for n, line in enumerate(path.read_text().splitlines(), 1)
                  for code in MARK.findall(line))


@pytest.mark.parametrize("path", CASES, ids=[p.name for p in CASES])
def test_lint_case(path):
    p = default_profile()
    got = sorted((d.span.line, d.code) for d in lint_program(frontend.lower_file(str(path), p), p))
    assert got == expected(path)
    if path.name.startswith("clean_"):
        assert got == []


def test_every_code_has_a_case():
    covered = {code for p in CASES for _, code in expected(p)}
    assert covered == set(CODES)


def test_documented_lint_example_is_current():
    """The warning shown in docs/diagnostics.md is what lint prints today."""
    from tests.support.golden import run_cli
    doc = (ROOT / "docs" / "diagnostics.md").read_text(encoding="utf-8")
    shown = [line for line in doc.splitlines() if line.startswith("warning[W")]
    assert shown
    out = run_cli(["lint", "tests/cli/inputs/warn_lint.uc"]).stdout
    for line in shown:
        assert line in out, line

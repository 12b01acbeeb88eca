"""Every example of docs/tutorial.md runs, in order, in one scratch folder
(tests/support/docblocks.py says how blocks are read)."""
import pytest

from tests.support.docblocks import run_page
from tests.support.golden import ROOT

pytest.importorskip("ucc.frontend")

TUTORIAL = ROOT / "docs" / "tutorial.md"


def test_tutorial_examples(tmp_path):
    ran, _ = run_page(TUTORIAL, tmp_path)
    assert ran >= 5

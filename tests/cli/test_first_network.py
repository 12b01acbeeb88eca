"""Every example of docs/first-network.md runs, in order, in one scratch folder: the
network from the standard library, its lint, runs on two engines, and the python that
loads and plots their --out arrays (tests/support/docblocks.py)."""
import numpy as np
import pytest

from tests.support.docblocks import run_page
from tests.support.golden import ROOT

pytest.importorskip("ucc.frontend")

PAGE = ROOT / "docs" / "first-network.md"


def test_first_network_examples(tmp_path):
    ran, written = run_page(PAGE, tmp_path)
    assert ran == 6                                        # 4 commands, 2 python blocks
    assert (tmp_path / "first-network.png").stat().st_size > 10_000
    w = np.load(tmp_path / "run-lanes" / "probes.npz")["syn.w@10"][:, 0, 0, :]
    # what the page says: the weights rise from 30 to a balance point (about 65) and stay
    # near it (the last quarter's spread is small next to the rise)
    assert (w[0] == 30).all() and 50 <= np.median(w[-1]) <= 80
    late = w[3 * len(w) // 4:]
    assert late.std(axis=0).mean() < 10 and 0 < late.min() and late.max() < 127

"""Hand-written ucc-policy/1 Q-tables as files (tests/support/policies.py) for the
environment and `ucc eval` tests."""
from __future__ import annotations

import json

import pytest

from tests.support.policies import falling_policy


@pytest.fixture
def good_policy(tmp_path):
    """k = 10: a PD-like rule that balances for the whole 200 steps."""
    p = tmp_path / "good.json"
    p.write_text(json.dumps(falling_policy(10.0)))
    return p


@pytest.fixture
def so_so_policy(tmp_path):
    """theta_dot's sign alone: the pole stays up, the cart drifts off (mean ~180)."""
    p = tmp_path / "so_so.json"
    p.write_text(json.dumps(falling_policy(0.0)))
    return p

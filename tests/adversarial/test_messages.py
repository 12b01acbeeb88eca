"""The checker of tests/support/messages.py finds a list that repeats a name, in every
form ucc lists names, and only in diagnostics' own lines."""
from __future__ import annotations

import pytest

from tests.support.messages import repeated_names

REPEATS = [
    ("x.yaml:3:1: error[E1105]: connectoins: unknown key 'connectoins'\n"
     "  = note: did you mean 'connections' or 'connections'?"),
    "  = note: allowed keys: program, size, params, size",
    "error[E0912]: loihi3: no such chip profile (built in: loihi2, loihi2)",
    "error[E1116]: unknown name 'sed' (known: seed, agent, i, n, seed)",
    "error[E1118]: A.x: no such port (input ports: a, b, a)",
    "error[E0930]: --platform: unknown platform 'gpu'; choose from vm, cpu, vm (comma-separated)",
    "warning[W1602]: weight: did you mean 'w' or 'x' or 'w'?",
]
CLEAN = [
    "  = note: did you mean 'connections'?",
    "  = note: allowed keys: program, size, params, init",
    "error[E0912]: loihi3: no such chip profile (built in: loihi2)",
    # source lines quoted under a diagnostic are the user's text, not ucc's list
    ("x.yaml:2:5: error[E1105]: a: unknown key 'a'\n"
     "    2 | a: allowed keys: b, b\n"),
    "allowed keys: b, b   (not a diagnostic line)",
]


@pytest.mark.parametrize("text", REPEATS)
def test_a_repeated_name_is_found(text):
    assert repeated_names(text), text


@pytest.mark.parametrize("text", CLEAN)
def test_lists_without_repeats_pass(text):
    assert repeated_names(text) == [], text

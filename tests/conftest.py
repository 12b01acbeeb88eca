"""Shared pytest options: ``--update-golden`` rewrites golden CLI outputs."""
from __future__ import annotations


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true", default=False,
                     help="rewrite tests/golden/* from the current outputs")

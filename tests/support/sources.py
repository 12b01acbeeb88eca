"""The .uc files the project ships (``programs/``, the standard library and its
templates) and the front-end cases, as paths relative to the repository root (pytest ids
and diagnostics read well)."""
from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _below(folder: str, pattern: str = "**/*.uc") -> list[str]:
    return sorted(str(p.relative_to(ROOT)) for p in (ROOT / folder).glob(pattern))


SHIPPED = _below("programs") + _below("ucc/stdlib")
CASES = _below("tests/cases", "*.uc")

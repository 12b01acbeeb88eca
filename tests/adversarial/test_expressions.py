"""Init and seed expressions are bounded before any work: their length, and the size of
every integer they can build (judged from the expression, names below 2^64)."""
from __future__ import annotations

import time

import numpy as np
import pytest

from vm import initexpr
from vm.initexpr import InitExprError, compile_expr

BOMBS = {
    "power tower": ("((((((seed+2)**64)**64)**64)**64)**64)**64", 5),
    "short tower": ("((((seed+2)**64)**64)**64)**64", 3),
    "a power too many": ("seed**5", 0),
    "shift": ("(seed << 64) << 64 << 64 << 64", 0),
    "product": ("seed*seed*seed*seed*seed", 0),
    "huge literal": ("1" + "0" * 100, 0),
}


@pytest.mark.parametrize("name", BOMBS)
def test_resource_bombs_are_refused_at_once_with_a_column(name):
    text, col = BOMBS[name]
    t0 = time.perf_counter()
    with pytest.raises(InitExprError, match="bits") as e:
        compile_expr(text)
    assert time.perf_counter() - t0 < 0.05
    assert e.value.col == col


def test_length_and_depth_limits():
    with pytest.raises(InitExprError, match="characters"):
        compile_expr("+".join(["1"] * 30_000))
    with pytest.raises(InitExprError):
        compile_expr("(" * 300 + "1" + ")" * 300)


@pytest.mark.parametrize("text", [
    "(seed * 2654435761 + 12345) % 8388608",      # the shipped networks' hashes
    "(seed * 65793 + i * 4282663) % 8388608",
    "(seed * 40503 + 777) % 8388607 + 1",
    "2**64 - 1", "seed**4", "~seed ^ (agent << 40) | n", "-(i // 3) % 7",
])
def test_ordinary_expressions_pass_and_stay_within_the_bound(text):
    code = compile_expr(text)
    seeds = np.array([0, 1, 2**64 - 1], dtype=object)
    v = initexpr.evaluate(code, seeds, 4, 64)
    assert v.shape == (3, 4)
    env = {"seed": 2**64 - 1, "agent": 2**64 - 1, "i": 2**64 - 1, "n": 2**64 - 1}
    assert abs(eval(code, {"__builtins__": {}}, env)).bit_length() <= initexpr.MAX_BITS


def test_seeds_beyond_64_bits_are_refused():
    code = compile_expr("seed + 1")
    with pytest.raises(InitExprError, match="seed"):
        initexpr.evaluate(code, np.array([2**64], dtype=object), 1, 24)

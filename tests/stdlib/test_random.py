"""The library's generators (lcg.uc, xorshift.uc) step by step in the VM against their
defining recurrences, and xorshift24's full period from its matrix over GF(2)."""
from __future__ import annotations

import numpy as np
import pytest

from tests.support.harness import Neuron

BITS = 24
MASK = (1 << BITS) - 1
SHIFTS = (5, 9, 11)                      # xorshift.uc's triple


def xorshift(x: int) -> int:
    a, b, c = SHIFTS
    x ^= (x << a) & MASK
    x ^= x >> b
    return x ^ ((x << c) & MASK)


def lcg(x: int) -> int:
    return (65793 * x + 4282663) % (1 << 23)


def _program(tmp_path, include, fn):
    p = tmp_path / "gen.uc"
    p.write_text(f"include <{include}>\nstate x: i24 = 1\nx = {fn}(x)\n")
    return str(p)


@pytest.mark.parametrize("include, fn, model, seeds", [
    ("xorshift.uc", "xorshift24", xorshift, [1, 2, 0x7FFFFF, 0x800000, MASK, 123456]),
    ("lcg.uc", "lcg_next", lcg, [0, 1, 12345, (1 << 23) - 1]),
])
def test_generator_follows_its_recurrence(tmp_path, include, fn, model, seeds):
    signed = [s - (1 << BITS) if s >= 1 << (BITS - 1) else s for s in seeds]
    n = Neuron(_program(tmp_path, include, fn), size=len(seeds), init={"x": signed})
    xs = list(seeds)
    for step in range(3000):
        n.step()
        xs = [model(x) for x in xs]
        got = [int(v) & MASK for v in n.reg("x")[0]]
        assert got == xs, step


def _matrix(step):
    return [step(1 << i) for i in range(BITS)]        # column i: the image of bit i


def _mul(a, b):
    out = []
    for col in b:
        v, i = 0, 0
        while col:
            if col & 1:
                v ^= a[i]
            col >>= 1
            i += 1
        out.append(v)
    return out


def _pow(m, e):
    r = [1 << i for i in range(BITS)]
    while e:
        if e & 1:
            r = _mul(m, r)
        m = _mul(m, m)
        e >>= 1
    return r


def test_xorshift24_has_full_period():
    """The transition matrix T has order 2^24 - 1 = 3^2 * 5 * 7 * 13 * 17 * 241: every
    nonzero state lies on one cycle."""
    t, one, order = _matrix(xorshift), [1 << i for i in range(BITS)], MASK
    assert 3 ** 2 * 5 * 7 * 13 * 17 * 241 == order
    assert _pow(t, order) == one
    for p in (3, 5, 7, 13, 17, 241):
        assert _pow(t, order // p) != one, p


def test_xorshift_uniform_bits():
    """Every bit of the 24 is set about half the time over 4096 steps."""
    x, counts = 1, np.zeros(BITS)
    for _ in range(4096):
        x = xorshift(x)
        counts += [(x >> i) & 1 for i in range(BITS)]
    assert (abs(counts / 4096 - 0.5) < 0.04).all()

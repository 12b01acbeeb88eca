"""The paper's linear congruential generator (cc65's ``rand`` constants).

    X_{n+1} = (65793 * X_n + 4282663) mod 2^23

65793 = 2^16 + 2^8 + 1, so the product is three shifted adds.  Values are 23-bit
unsigned.  The low bits of a power-of-two-modulus LCG have short periods (bit 0
alternates), so consumers must take *high* bits: :func:`bit` returns bit 22 and
:func:`uniform_q12` scales the whole 23-bit value.
"""
from __future__ import annotations

A = 65793
C = 4282663
BITS = 23
M = 1 << BITS
MASK = M - 1


def next_x(x: int) -> int:
    """One LCG step (the microcode: ``mulm``, ``addm``, ``zext 23``)."""
    return (A * x + C) & MASK


class LCG:
    """A stateful stream; ``seed`` is reduced to 23 bits."""

    __slots__ = ("x",)

    def __init__(self, seed: int):
        self.x = int(seed) & MASK

    def next(self) -> int:
        self.x = (A * self.x + C) & MASK
        return self.x

    def random(self) -> float:
        """A float in [0, 1): the next value / 2^23."""
        return self.next() / M

    def bit(self) -> int:
        """The top bit (bit 22) of the next value: a fair coin."""
        return self.next() >> (BITS - 1)


def seeds_from(seed: int, n: int) -> list[int]:
    """``n`` independent-looking 23-bit LCG seeds derived from an integer seed."""
    import numpy as np
    ss = np.random.SeedSequence(int(seed))
    return [int(v) & MASK for v in ss.generate_state(n, dtype=np.uint32)]

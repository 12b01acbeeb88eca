"""Arithmetic kernels: the few primitives the ISA semantics are written against.

Every instruction's semantics (``ucc/isa/table.py``) is one small function of a kernel
``m`` and its operand values.  The reference interpreter calls it with :class:`Scalar`
(plain Python ints, one neuron at a time); the batched engine calls the *same* function
with :class:`Array` (int64 numpy arrays, all agents and neurons at once).  The function
body may use only ``+ - * & | ^ ~ << >> < <= == != abs`` and the kernel's methods, which
mean the same thing on Python ints and on int64 arrays holding values of at most 56 bits.
That is what makes the two engines agree bit for bit.

Results are exact (unbounded) integers; :meth:`bound` then applies the instruction's
overflow policy to the state width:

* ``wrap`` – two's-complement wrap-around; an overflow *event* is reported when the exact
  value did not fit;
* ``sat``  – saturate to [-2^(w-1), 2^(w-1)-1]; an event when it had to clip;
* ``mod``  – wrap-around that is the intent (RNGs, hashes): never an event;
* ``exact``– the result always fits (bitwise ops, min/max, comparisons): never an event.
"""
from __future__ import annotations

import numpy as np

POLICIES = ("wrap", "sat", "mod", "exact")


class _Base:
    def __init__(self, bits: int, imm_bits: int = 16):
        self.bits = bits
        self.imm_bits = imm_bits
        self.mask = (1 << bits) - 1
        self.lo = -(1 << (bits - 1))
        self.hi = (1 << (bits - 1)) - 1
        self.half = 1 << (bits - 1)

    @classmethod
    def for_profile(cls, p):
        return cls(p.state_bits, p.imm_bits)

    def wrapv(self, v):
        return ((v + self.half) & self.mask) - self.half


class Scalar(_Base):
    """Kernel over Python ints (the reference interpreter)."""

    array = False

    @staticmethod
    def where(c, x, y):
        return x if c else y

    @staticmethod
    def min(a, b):
        return a if a <= b else b

    @staticmethod
    def max(a, b):
        return a if a >= b else b

    @staticmethod
    def b2i(c):
        return 1 if c else 0

    def bound(self, v, policy):
        """Return (value, overflowed) for an exact result ``v`` under ``policy``."""
        if policy == "exact":
            return v, False
        if policy == "sat":
            r = self.lo if v < self.lo else self.hi if v > self.hi else v
            return r, r != v
        r = self.wrapv(v)
        return r, (policy == "wrap" and r != v)

    def clip(self, v, lo, hi):
        r = lo if v < lo else hi if v > hi else v
        return r, r != v


class Array(_Base):
    """Kernel over int64 numpy arrays (the batched engine)."""

    array = True

    @staticmethod
    def where(c, x, y):
        return np.where(c, x, y)

    @staticmethod
    def min(a, b):
        return np.minimum(a, b)

    @staticmethod
    def max(a, b):
        return np.maximum(a, b)

    @staticmethod
    def b2i(c):
        return np.asarray(c).astype(np.int64)

    def bound(self, v, policy):
        v = np.asarray(v, dtype=np.int64)
        if policy == "exact":
            return v, np.zeros(v.shape, dtype=bool)
        if policy == "sat":
            r = np.clip(v, self.lo, self.hi)
            return r, r != v
        r = self.wrapv(v)
        if policy == "wrap":
            return r, r != v
        return r, np.zeros(v.shape, dtype=bool)

    def clip(self, v, lo, hi):
        v = np.asarray(v, dtype=np.int64)
        r = np.clip(v, lo, hi)
        return r, r != v

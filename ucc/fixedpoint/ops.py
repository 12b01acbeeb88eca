"""Integer helpers named after ucc ISA instructions (``ucc/isa/table.py``).

Each helper computes exactly what the instruction of the same name computes on 24-bit
two's-complement registers, including its overflow policy (wrap / sat / mod).  The
fixed-point CartPole is written only with these, so that it translates one to one into
``programs/cartpole.uc``.  ``tests/baseline/test_fixed_cartpole.py`` checks every helper
against the ISA table's own semantics functions.

Overflow events (a ``wrap`` result that did not fit, a ``sat`` that had to clip) are
counted in :data:`EVENTS`; with :data:`STRICT` on (the default) they raise
:class:`FixedOverflow` instead, which is the "debug mode" the design asks for: every
value stays inside 24-bit signed at every step or the model fails loudly.
"""
from __future__ import annotations

BITS = 24
LO = -(1 << (BITS - 1))
HI = (1 << (BITS - 1)) - 1
MASK = (1 << BITS) - 1
HALF = 1 << (BITS - 1)
WIMM_LO, WIMM_HI = -(1 << 21), (1 << 21) - 1     # ldi: 22-bit signed immediate
SIMM_LO, SIMM_HI = -(1 << 15), (1 << 15) - 1     # addi/slti: 16-bit signed immediate

STRICT = True
EVENTS = {"count": 0}


class FixedOverflow(ArithmeticError):
    pass


def _event(op, v):
    EVENTS["count"] += 1
    if STRICT:
        raise FixedOverflow(f"{op}: exact result {v} does not fit in {BITS}-bit signed")


def _sat(op, v):
    if v < LO:
        _event(op, v)
        return LO
    if v > HI:
        _event(op, v)
        return HI
    return v


def _wrap(op, v):
    r = ((v + HALF) & MASK) - HALF
    if r != v:
        _event(op, v)
    return r


def _mod(v):
    return ((v + HALF) & MASK) - HALF


def _reg(*vs):
    for v in vs:
        if not (LO <= v <= HI):
            raise FixedOverflow(f"operand {v} is not a {BITS}-bit signed register value")


# -- moves and constants
def ldi(v):
    if not (WIMM_LO <= v <= WIMM_HI):
        raise FixedOverflow(f"ldi: {v} does not fit the 22-bit signed immediate")
    return v


def const(v):
    """A constant that may need more than one instruction (lui + ori); must fit 24 bits."""
    _reg(v)
    return v


# -- arithmetic
def add(a, b):
    return _wrap("add", a + b)


def sub(a, b):
    return _wrap("sub", a - b)


def adds(a, b):
    return _sat("adds", a + b)


def subs(a, b):
    return _sat("subs", a - b)


def addi(a, i):
    if not (SIMM_LO <= i <= SIMM_HI):
        raise FixedOverflow(f"addi: {i} does not fit the 16-bit signed immediate")
    return _wrap("addi", a + i)


def neg(a):
    return _wrap("neg", -a)


def abs_(a):
    return _sat("abs", -a if a < 0 else a)


# -- multiply
def mul(a, b):
    """Low 24 bits of the exact product (wrap)."""
    return _wrap("mul", a * b)


def mulm(a, b):
    """Product modulo 2^24, intended (RNGs): never an event."""
    return _mod(a * b)


def addm(a, b):
    return _mod(a + b)


def mulsh(a, b, n):
    """floor(a*b / 2^n), exact product, saturating."""
    return _sat("mulsh", (a * b) >> n)


def mulshr(a, b, n):
    """a*b / 2^n rounded to nearest (ties toward +inf), exact product, saturating."""
    return _sat("mulshr", (a * b + ((1 << n) >> 1)) >> n)


# -- shifts
def srai(a, n):
    """floor(a / 2^n)."""
    return a >> n


def srari(a, n):
    """a / 2^n rounded to nearest (ties toward +inf), saturating."""
    return _sat("srari", (a + ((1 << n) >> 1)) >> n)


def slli(a, n):
    return _wrap("slli", a << n)


def zext(a, n):
    return (a & ((1 << n) - 1)) if n < BITS else a


# -- compare and select
def slt(a, b):
    return 1 if a < b else 0


def min_(a, b):
    return a if a <= b else b


def max_(a, b):
    return a if a >= b else b


def or_(a, b):
    return a | b

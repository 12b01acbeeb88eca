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

Two more kernels read the same functions instead of running them: :class:`C` turns a sem
into the C expression of its exact result (for the compiled and lanes engines) and
:meth:`C.bound` gives the C of the policy; :class:`Magnitude` evaluates it on intervals
and bounds the magnitude of every intermediate (:func:`max_intermediate`: whether the
C is exact on narrow lanes).
"""
from __future__ import annotations

import numbers
import re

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


# --------------------------------------------------------------------------- C kernel
I64_MIN, I64_MAX = -(1 << 63), (1 << 63) - 1


class CExprError(ValueError):
    """A value or operation the C kernel cannot express exactly."""


def c_int(v) -> str:
    """A C integer literal for ``v``; refuses anything that is not an int in int64 range
    (the same spelling as cgen's ``_int``)."""
    if isinstance(v, bool) or not isinstance(v, numbers.Integral):
        raise CExprError(f"not an integer: {v!r}")
    v = int(v)
    if not I64_MIN <= v <= I64_MAX:
        raise CExprError(f"integer {v} does not fit int64")
    if v == I64_MIN:
        return "(-9223372036854775807LL - 1)"
    return f"{v}LL" if v >= 0 else f"({v}LL)"


def _amount(s) -> None:
    """Refuse a constant shift amount C cannot shift by (C: UB outside 0..63)."""
    if isinstance(s, numbers.Integral) and not isinstance(s, bool) and not 0 <= s <= 63:
        raise CExprError(f"shift amount {s} outside 0..63")


def _atomic(s: str) -> bool:
    """Whether C text needs no parentheses: a word (identifier, literal) or ``(...)`` /
    ``f(...)`` whose first parenthesis closes at the end."""
    if re.fullmatch(r"\w+", s):
        return True
    m = re.match(r"\w*\(", s)
    depth = 0
    for k in range(m.end() - 1 if m else len(s), len(s)):
        depth += {"(": 1, ")": -1}.get(s[k], 0)
        if depth == 0:
            return k == len(s) - 1
    return False


class CVal:
    """A C expression built by the :class:`C` kernel: ``s`` is its text, fully
    parenthesised (an identifier, a literal or ``(...)``); ``cond`` marks a condition
    (a comparison: 0 / 1 in C, -1 / 0 in a GCC vector), which arithmetic refuses."""

    __slots__ = ("s", "cond")
    __array_ufunc__ = None          # numpy integers defer to our reflected operators
    __hash__ = None

    def __init__(self, s: str, cond: bool = False):
        self.s = s if _atomic(s) else f"({s})"
        self.cond = cond

    def __repr__(self):
        return f"CVal({self.s!r}{', cond=True' if self.cond else ''})"

    def __bool__(self):
        raise TypeError("a C expression has no truth value (use m.where / m.min / m.max)")

    # operands
    @staticmethod
    def _num(x) -> str:
        """The C text of a numeric operand (a non-condition CVal or a Python int)."""
        if isinstance(x, CVal):
            if x.cond:
                raise TypeError("a condition used as a number (use m.b2i)")
            return x.s
        return c_int(x)

    def _bin(self, op, y, swap=False):
        x, y = self._num(self), self._num(y)
        return CVal(f"({y} {op} {x})" if swap else f"({x} {op} {y})")

    def _logic(self, op, y, swap=False):
        """&, |, ^: on two numbers, or on two conditions (0/1 and -1/0 both stay closed)."""
        if isinstance(y, CVal) and self.cond and y.cond:
            return CVal(f"({self.s} {op} {y.s})", cond=True)
        return self._bin(op, y, swap)

    def _cmp(self, op, y):
        if op in ("==", "!=") and isinstance(y, CVal) and self.cond and y.cond:
            return CVal(f"({self.s} {op} {y.s})", cond=True)
        return CVal(f"({self._num(self)} {op} {self._num(y)})", cond=True)

    def __add__(self, y): return self._bin("+", y)
    def __radd__(self, y): return self._bin("+", y, True)
    def __sub__(self, y): return self._bin("-", y)
    def __rsub__(self, y): return self._bin("-", y, True)
    def __mul__(self, y): return self._bin("*", y)
    def __rmul__(self, y): return self._bin("*", y, True)
    def __and__(self, y): return self._logic("&", y)
    def __rand__(self, y): return self._logic("&", y, True)
    def __or__(self, y): return self._logic("|", y)
    def __ror__(self, y): return self._logic("|", y, True)
    def __xor__(self, y): return self._logic("^", y)
    def __rxor__(self, y): return self._logic("^", y, True)
    def __lt__(self, y): return self._cmp("<", y)
    def __le__(self, y): return self._cmp("<=", y)
    def __gt__(self, y): return self._cmp(">", y)
    def __ge__(self, y): return self._cmp(">=", y)
    def __eq__(self, y): return self._cmp("==", y)
    def __ne__(self, y): return self._cmp("!=", y)
    def __neg__(self): return CVal(f"(-{self._num(self)})")
    def __invert__(self): return CVal(f"(~{self._num(self)})")

    def __abs__(self):
        x = self._num(self)
        return CVal(f"({x} < 0LL ? -{x} : {x})")

    def __lshift__(self, s):
        # C's << of a negative value is UB: SHL shifts it as unsigned
        _amount(s)
        return CVal(f"SHL({self._num(self)}, {self._num(s)})")

    def __rlshift__(self, y):
        x, s = self._num(y), self._num(self)
        if y >= 0:
            return CVal(f"({x} << {s})")
        return CVal(f"(-({c_int(-y)} << {s}))")        # y < 0: -(|y| << s)

    def __rshift__(self, s):
        _amount(s)                                     # GCC: >> of signed is arithmetic
        return self._bin(">>", s)

    def __rrshift__(self, y): return self._bin(">>", y, True)


class C(_Base):
    """Kernel that turns a semantics function into C: called with ``CVal("a")``,
    ``CVal("b")`` and a Python-int immediate, a sem returns the C expression of its
    exact result (a condition for branches), valid as C on ``int64_t`` operands and as
    C++ on GCC vectors of int64 lanes (given the SHL and BOOL of vm.codegen.cgen
    and vm.codegen.lanes).  Python ints fold before they reach it; :meth:`expr` spells the
    result, whatever its type, as C text."""

    @staticmethod
    def where(c, x, y):
        if isinstance(c, CVal):
            if not c.cond:
                raise TypeError("m.where needs a condition")
            return CVal(f"({c.s} ? {CVal._num(x)} : {CVal._num(y)})")
        return x if c else y

    @staticmethod
    def min(a, b):
        if isinstance(a, CVal) or isinstance(b, CVal):
            x, y = CVal._num(a), CVal._num(b)
            return CVal(f"({x} <= {y} ? {x} : {y})")
        return Scalar.min(a, b)

    @staticmethod
    def max(a, b):
        if isinstance(a, CVal) or isinstance(b, CVal):
            x, y = CVal._num(a), CVal._num(b)
            return CVal(f"({x} >= {y} ? {x} : {y})")
        return Scalar.max(a, b)

    @staticmethod
    def b2i(c):
        if isinstance(c, CVal):
            if not c.cond:
                raise TypeError("m.b2i needs a condition")
            return CVal(f"BOOL{c.s}")
        return 1 if c else 0

    @staticmethod
    def expr(value) -> str:
        """C text of what a sem returned: a CVal's text, a Python int (or bool) as a
        literal."""
        if isinstance(value, CVal):
            return value.s
        return c_int(int(value) if isinstance(value, bool) else value)

    def bound(self, v="v", policy="wrap", r="r") -> tuple[str, bool]:
        """(C statement setting ``r`` from the exact value ``v`` under ``policy``,
        whether an overflow event is possible: ``r != v`` then signals it) -- the C of
        :meth:`Scalar.bound`."""
        v = v.s if isinstance(v, CVal) else v if _atomic(v) else f"({v})"
        if policy == "exact":
            return f"{r} = {v};", False
        if policy == "sat":
            lo, hi = c_int(self.lo), c_int(self.hi)
            return f"{r} = {v} < {lo} ? {lo} : {v} > {hi} ? {hi} : {v};", True
        if policy not in ("wrap", "mod"):
            raise ValueError(f"unknown policy {policy!r}")
        h = c_int(self.half)
        return f"{r} = (({v} + {h}) & {c_int(self.mask)}) - {h};", policy == "wrap"


# --------------------------------------------------------------------------- magnitudes
def _bits(v: int) -> int:
    """Bits n such that v lies in [-2^n, 2^n - 1]."""
    return (v if v >= 0 else ~v).bit_length()


def _and(xl: int, xh: int, yl: int, yh: int) -> tuple[int, int]:
    """[lo, hi] of a & b for a in [xl, xh], b in [yl, yh], by the operands' signs: both
    >= 0: in [0, min(a, b)]; one < 0 <= the other: in [0, the other]; both < 0: in
    [a + b + 1, min(a, b)] and n-bit negative."""
    his = []
    if xh >= 0 and yh >= 0:
        his.append(min(xh, yh))
    if xl < 0 <= yh:
        his.append(yh)
    if yl < 0 <= xh:
        his.append(xh)
    lo = 0
    if xl < 0 and yl < 0:
        his.append(min(xh, yh, -1))
        lo = max(-(1 << max(_bits(xl), _bits(yl))), xl + yl + 1)
    return lo, max(his)


class IVal:
    """An interval [lo, hi] containing every value an intermediate can take, made by a
    :class:`Magnitude` kernel ``k`` (every operation reports its operands and result to
    it); ``cond`` marks a condition (a comparison)."""

    __slots__ = ("k", "lo", "hi", "cond")
    __array_ufunc__ = None
    __hash__ = None

    def __init__(self, k, lo: int, hi: int, cond: bool = False):
        self.k, self.lo, self.hi, self.cond = k, int(lo), int(hi), cond

    def __repr__(self):
        return f"IVal({self.lo}, {self.hi}{', cond=True' if self.cond else ''})"

    def __bool__(self):
        raise TypeError("an interval has no truth value (use m.where / m.min / m.max)")

    def _op(self, y, f, swap=False):
        x, y = _interval(self.k, self), _interval(self.k, y)
        if swap:
            x, y = y, x
        return self.k._new(*f(x, y), x, y)

    def _logic(self, y, f, swap=False):
        """&, |, ^: on two numbers, or on two conditions (a condition)."""
        if isinstance(y, IVal) and self.cond and y.cond:
            return self.k._new(0, 1, cond=True)
        return self._op(y, f, swap)

    def _cmp(self, y, eq=False):
        """A comparison of two numbers (== and != also of two conditions)."""
        if eq and isinstance(y, IVal) and self.cond and y.cond:
            return self.k._new(0, 1, cond=True)
        return self.k._new(0, 1, _interval(self.k, self), _interval(self.k, y), cond=True)

    @staticmethod
    def _add(x, y): return x.lo + y.lo, x.hi + y.hi

    @staticmethod
    def _sub(x, y): return x.lo - y.hi, x.hi - y.lo

    @staticmethod
    def _mul(x, y):
        c = [p * q for p in (x.lo, x.hi) for q in (y.lo, y.hi)]
        return min(c), max(c)

    @staticmethod
    def _shift(x, s, left):
        """x << s or x >> s: monotone in x and in s, so the corners bound it."""
        if s.lo < 0 or s.hi > 63:
            raise ValueError(f"shift amount in [{s.lo}, {s.hi}] outside 0..63")
        c = [(p << q) if left else (p >> q) for p in (x.lo, x.hi) for q in (s.lo, s.hi)]
        return min(c), max(c)

    @staticmethod
    def _bitwise(op):
        """x op y for & | ^: exact for points; else case by case on the operands' signs
        (see :func:`_and`; a | b = ~(~a & ~b); a ^ b <= a + b for a, b >= 0 and
        ~a ^ b = ~(a ^ b)), n-bit operands giving an n-bit result."""
        def f(x, y):
            if x.lo == x.hi and y.lo == y.hi:
                v = {"&": x.lo & y.lo, "|": x.lo | y.lo, "^": x.lo ^ y.lo}[op]
                return v, v
            if op == "&":
                return _and(x.lo, x.hi, y.lo, y.hi)
            if op == "|":              # a | b = ~(~a & ~b)
                lo, hi = _and(~x.hi, ~x.lo, ~y.hi, ~y.lo)
                return ~hi, ~lo
            n = max(_bits(x.lo), _bits(x.hi), _bits(y.lo), _bits(y.hi))
            his, los = [], []          # same signs: >= 0; different signs: < 0
            if x.hi >= 0 and y.hi >= 0:
                his.append(min((1 << n) - 1, x.hi + y.hi))
            if x.lo < 0 and y.lo < 0:
                his.append(min((1 << n) - 1, ~x.lo + ~y.lo))
            if x.lo < 0 <= y.hi:
                los.append(max(-(1 << n), x.lo - y.hi))
            if y.lo < 0 <= x.hi:
                los.append(max(-(1 << n), y.lo - x.hi))
            return min(los, default=0), max(his, default=-1)
        return f

    def __add__(self, y): return self._op(y, self._add)
    def __radd__(self, y): return self._op(y, self._add, True)
    def __sub__(self, y): return self._op(y, self._sub)
    def __rsub__(self, y): return self._op(y, self._sub, True)
    def __mul__(self, y): return self._op(y, self._mul)
    def __rmul__(self, y): return self._op(y, self._mul, True)
    def __and__(self, y): return self._logic(y, self._bitwise("&"))
    def __rand__(self, y): return self._logic(y, self._bitwise("&"), True)
    def __or__(self, y): return self._logic(y, self._bitwise("|"))
    def __ror__(self, y): return self._logic(y, self._bitwise("|"), True)
    def __xor__(self, y): return self._logic(y, self._bitwise("^"))
    def __rxor__(self, y): return self._logic(y, self._bitwise("^"), True)
    def __lshift__(self, s): return self._op(s, lambda x, s: self._shift(x, s, True))
    def __rlshift__(self, y): return self._op(y, lambda x, s: self._shift(x, s, True), True)
    def __rshift__(self, s): return self._op(s, lambda x, s: self._shift(x, s, False))
    def __rrshift__(self, y): return self._op(y, lambda x, s: self._shift(x, s, False), True)
    __lt__ = __le__ = __gt__ = __ge__ = _cmp
    def __eq__(self, y): return self._cmp(y, True)
    def __ne__(self, y): return self._cmp(y, True)

    def __neg__(self):
        x = _interval(self.k, self)
        return self.k._new(-x.hi, -x.lo, x)

    def __invert__(self):
        x = _interval(self.k, self)
        return self.k._new(-x.hi - 1, -x.lo - 1, x)

    def __abs__(self):
        # the C computes -x for every value: its magnitude is x's
        x = _interval(self.k, self)
        if x.lo >= 0:
            return self.k._new(x.lo, x.hi, x)
        if x.hi <= 0:
            return self.k._new(-x.hi, -x.lo, x)
        return self.k._new(0, max(-x.lo, x.hi), x)


def _interval(k, x) -> IVal:
    """A numeric operand as an interval of kernel ``k`` (a Python int as a point)."""
    if isinstance(x, IVal):
        if x.cond:
            raise TypeError("a condition used as a number (use m.b2i)")
        return x
    if isinstance(x, bool) or not isinstance(x, numbers.Integral):
        raise TypeError(f"not an integer: {x!r}")
    return IVal(k, x, x)


class Magnitude(_Base):
    """Interval kernel: evaluating a sem on :class:`IVal` operands gives an interval of
    its result and records in :attr:`peak` the largest magnitude of any value the
    evaluation produced or combined (register operands, constants it met, every
    intermediate, the result) -- what bounds the lanes of the C the :class:`C` kernel
    makes from the same sem.  Python-int arithmetic inside the sem is folded before the
    kernel sees it (as the C kernel folds it into one literal)."""

    def __init__(self, bits: int, imm_bits: int = 16):
        super().__init__(bits, imm_bits)
        self.peak = 0

    def _note(self, v) -> None:
        if isinstance(v, IVal):
            self.peak = max(self.peak, abs(v.lo), abs(v.hi))
        else:
            self.peak = max(self.peak, abs(int(v)))

    def _new(self, lo, hi, *operands, cond=False) -> IVal:
        for x in operands:
            self._note(x)
        r = IVal(self, lo, hi, cond)
        self._note(r)
        return r

    def where(self, c, x, y):
        if isinstance(c, IVal):
            if not c.cond:
                raise TypeError("m.where needs a condition")
            x, y = _interval(self, x), _interval(self, y)
            return self._new(min(x.lo, y.lo), max(x.hi, y.hi), x, y)
        return x if c else y

    def min(self, a, b):
        if isinstance(a, IVal) or isinstance(b, IVal):
            x, y = _interval(self, a), _interval(self, b)
            return self._new(min(x.lo, y.lo), min(x.hi, y.hi), x, y)
        return Scalar.min(a, b)

    def max(self, a, b):
        if isinstance(a, IVal) or isinstance(b, IVal):
            x, y = _interval(self, a), _interval(self, b)
            return self._new(max(x.lo, y.lo), max(x.hi, y.hi), x, y)
        return Scalar.max(a, b)

    def b2i(self, c):
        if isinstance(c, IVal):
            if not c.cond:
                raise TypeError("m.b2i needs a condition")
            return self._new(0, 1)
        return 1 if c else 0

    def evaluate(self, ins, lo: int, hi: int, i: int):
        """(result interval or int, peak) of ``ins.sem`` with register operands in
        [lo, hi] and immediate ``i``; raises TypeError / ValueError where it cannot."""
        self.peak = 0
        r = ins.sem(self, IVal(self, lo, hi), IVal(self, lo, hi), i)
        self._note(r)
        return r, self.peak

    def max_intermediate(self, ins, A, i: int) -> int | None:
        """The largest magnitude of any intermediate of ``ins``'s semantics with every
        register operand in [-A, A] (or in [lo, hi] when ``A`` is a pair) and immediate
        ``i``; None where the kernel cannot bound it (an unsupported operation, a shift
        amount that may leave 0..63)."""
        lo, hi = (-A, A) if isinstance(A, numbers.Integral) else A
        try:
            return self.evaluate(ins, lo, hi, i)[1]
        except (TypeError, ValueError):
            return None


def max_intermediate(ins, A, i: int, prof) -> int | None:
    """:meth:`Magnitude.max_intermediate` for a profile (anything with ``state_bits``
    and ``imm_bits``)."""
    return Magnitude(prof.state_bits, prof.imm_bits).max_intermediate(ins, A, i)

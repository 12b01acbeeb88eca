"""The C kernel that writes statements, for running vm.semantics into generated C.

:class:`ucc.isa.kernels.C` turns a semantics function into one C expression.  The step
semantics (:mod:`vm.semantics`) use a value several times (a sum that is compared,
selected and stored), so :class:`CBlock` also keeps a list of statements: ``let`` names
a value once (``const T q_3 = ...;``) and ``clip`` writes the clip of a value with its
clip condition.  One block serves scalar C (``ctype="i64"``, conditions 0 / 1) and GCC
vectors (``ctype="V"`` or ``"VW"``, ``zero`` their zero vector, conditions -1 / 0).
:class:`CBit` marks a value that is 0 or 1 (x0, uK in the lanes): a product with it is
the mask ``-x & p`` instead of a multiplication (vm.semantics.product multiplies such
factors last).
"""
from __future__ import annotations

import re

from ucc.isa.kernels import C, CVal, c_int


class CBit(CVal):
    """A C value known to be 0 or 1: ``x * p`` is spelled ``(-x & p)``."""

    bit = True

    def __mul__(self, y):
        return CVal(f"(-{self.s} & {self._num(y)})")

    __rmul__ = __mul__


class CBlock(C):
    """C kernel with statements (``lines``): ``let`` and ``clip`` write them.

    ``ctype`` is the type of every named value; ``zero`` the zero of that type when it is
    a vector (a Python int becomes ``zero + literal``); ``clipw``: clips are spelled
    ``CLIPW(v, lo, hi)`` (min / max, the lanes' VW helper), else as ``v < lo ? lo : v >
    hi ? hi : v`` (GCC makes it min / max); the clip condition is r != v."""

    def __init__(self, ctype: str = "i64", zero: str | None = None, clipw: bool = False,
                 prefix: str = "q_"):
        super().__init__(64)
        self.ctype, self.zero, self.clipw, self.prefix = ctype, zero, clipw, prefix
        self.lines: list[str] = []
        self._n = 0

    def emit(self, line: str) -> None:
        self.lines.append(line)

    def num(self, v) -> str:
        """C text of a number as a value of the block's type."""
        if isinstance(v, CVal):
            if v.cond:
                raise TypeError("a condition used as a number")
            return v.s
        t = c_int(int(v))
        return t if self.zero is None else f"({self.zero} + {t})"

    def flag(self, c) -> str:
        """C text of a condition as a value of the block's type (0 / 1 in scalar C,
        -1 / 0 in vectors)."""
        if isinstance(c, CVal):
            if not c.cond:
                raise TypeError("a number used as a condition")
            return c.s
        if self.zero is None:
            return "1" if c else "0"
        return f"({self.zero} - 1)" if c else self.zero

    def where(self, c, x, y):
        """C.where, with constants spelled as values of the block's type (a vector's
        ``c ? 1 : 0`` needs vector operands)."""
        if isinstance(c, CVal) and self.zero is not None:
            x = x if isinstance(x, CVal) else CVal(self.num(x))
            y = y if isinstance(y, CVal) else CVal(self.num(y))
        return C.where(c, x, y)

    def let(self, v):
        """``v`` named by a statement (a name or a literal is returned as it is)."""
        if not isinstance(v, CVal) or re.fullmatch(r"\w+", v.s):
            return v
        name = f"{self.prefix}{self._n}"
        self._n += 1
        self.emit(f"const {self.ctype} {name} = {v.s};")
        return CVal(name, cond=v.cond)

    def clip(self, v, lo: int, hi: int):
        """(v clipped to [lo, hi], whether it clipped), as Scalar.clip."""
        if not isinstance(v, CVal):                  # a constant folds
            r = lo if v < lo else hi if v > hi else int(v)
            return r, r != v
        v = self.let(v)
        if self.clipw:
            r = self.let(CVal(f"CLIPW({v.s}, {c_int(lo)}, {c_int(hi)})"))
            return r, r != v
        r = self.let(self.where(v < lo, lo, self.where(v > hi, hi, v)))
        return r, r != v

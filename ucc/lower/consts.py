"""Exact compile-time evaluation of constant expressions (and ``fx``).

Operators on constants are evaluated exactly (unbounded integers, no wrapping); builtins
on constants are folded with the ISA's own semantics (``Instr.sem`` + the overflow
policy), so folding never disagrees with what the instruction would compute.  The final
value must fit wherever it is used (checked by the caller: E0302 / E0307).
"""
from __future__ import annotations

from fractions import Fraction

from ..check.codes import err
from ..isa.table import BY_NAME
from ..syntax import ast as A
from .scope import Silent

MAX_CONST_BITS = 512          # intermediate constants wider than this are an overflow
MAX_SHIFT = 256

# builtin -> (mnemonic for registers, arity, index of an argument that must be constant)
BUILTINS: dict[str, tuple[str, int, int | None]] = {
    "min": ("min", 2, None), "max": ("max", 2, None), "abs": ("abs", 1, None),
    "sat_add": ("adds", 2, None), "sat_sub": ("subs", 2, None),
    "mod_add": ("addm", 2, None), "mod_mul": ("mulm", 2, None),
    "mulsh": ("mulsh", 3, 2), "mulshr": ("mulshr", 3, 2),
    "shr_floor": ("sra", 2, None), "shr_round": ("srar", 2, None),
    "zext": ("zext", 2, 1), "sext": ("sext", 2, 1),
}
# builtins that are statements (no value), and compile-time only ones
STMT_BUILTINS = {"send": 2, "trace": 2}
CONST_BUILTINS = {"fx": 2}
ALL_BUILTINS = set(BUILTINS) | set(STMT_BUILTINS) | set(CONST_BUILTINS)


class ConstMixin:
    """Needs ``self.scopes``, ``self.profile`` and ``self.kernel``."""

    def _check_size(self, v: int, e: A.Expr) -> int:
        if v.bit_length() > MAX_CONST_BITS:
            raise err("E0307", f"constant expression overflows (more than {MAX_CONST_BITS} "
                               f"bits)", e.span)
        return v

    def const_value(self, e: A.Expr) -> int | None:
        """The exact value of ``e`` if it is a compile-time constant, else None."""
        if isinstance(e, A.Num):
            return e.value
        if isinstance(e, A.Float):
            raise Silent()            # E0502, reported by ucc.check.unsupported
        if isinstance(e, A.Name):
            s = self.scopes.lookup(e.id)
            if s is not None and s.kind == "const":
                return s.value
            if s is not None and s.kind == "poison":
                raise Silent()
            return None
        if isinstance(e, A.Unary):
            v = self.const_value(e.operand)
            if v is None:
                return None
            return {"-": -v, "~": ~v, "!": int(v == 0)}[e.op]
        if isinstance(e, A.Binary):
            if e.op in ("/", "%"):
                raise Silent()        # E0501, reported by ucc.check.unsupported
            a = self.const_value(e.left)
            if e.op in ("&&", "||"):
                # a side that decides makes the condition constant (the other side is
                # not evaluated: conditions should be free of side effects)
                decide = 0 if e.op == "&&" else 1
                if a is not None and bool(a) == bool(decide):
                    return decide
                b = self.const_value(e.right)
                if b is not None and bool(b) == bool(decide):
                    return decide
                if a is None or b is None:
                    return None
                return int(bool(b))
            if a is None:
                return None
            b = self.const_value(e.right)
            if b is None:
                return None
            return self._check_size(self._binop(e, a, b), e)
        if isinstance(e, A.Call):
            if e.name == "fx":
                return self.fx_value(e)
            spec = BUILTINS.get(e.name)
            if spec is None or len(e.args) != spec[1]:
                return None
            vals = []
            for a in e.args:
                v = self.const_value(a)
                if v is None:
                    return None
                vals.append(v)
            return self._fold_builtin(e, spec[0], vals)
        return None

    def _binop(self, e: A.Binary, a: int, b: int) -> int:
        op = e.op
        if op in ("<<", ">>"):
            if b < 0:
                raise err("E0302", f"shift amount {b} is negative", e.right.span)
            if b > MAX_SHIFT:
                if op == ">>":
                    return -1 if a < 0 else 0
                raise err("E0307", f"constant shift by {b} overflows", e.span)
            return a << b if op == "<<" else a >> b
        return {
            "+": lambda: a + b, "-": lambda: a - b, "*": lambda: a * b,
            "&": lambda: a & b, "|": lambda: a | b, "^": lambda: a ^ b,
            "==": lambda: int(a == b), "!=": lambda: int(a != b),
            "<": lambda: int(a < b), "<=": lambda: int(a <= b),
            ">": lambda: int(a > b), ">=": lambda: int(a >= b),
            "&&": lambda: int(bool(a) and bool(b)), "||": lambda: int(bool(a) or bool(b)),
        }[op]()

    def _fold_builtin(self, e: A.Call, mnemonic: str, vals: list[int]) -> int:
        lo, hi = self.profile.state_range
        for a, v in zip(e.args, vals):
            if not lo <= v <= hi:
                raise err("E0307", f"constant {v} does not fit the {self.profile.state_bits}"
                                   f"-bit registers that {e.name} operates on", a.span)
        sh = (1 << self.profile.shift_bits) - 1
        if e.name in ("shr_floor", "shr_round") and not 0 <= vals[1] <= sh:
            raise err("E0302", f"shift amount {vals[1]} is outside [0, {sh}]", e.args[1].span)
        if e.name in ("mulsh", "mulshr", "zext", "sext"):
            if not 0 <= vals[-1] <= sh:
                raise err("E0302", f"{e.name}: bit count {vals[-1]} is outside [0, {sh}]",
                          e.args[-1].span)
        ins = BY_NAME[mnemonic]
        a = vals[0]
        b = vals[1] if len(vals) > 1 else 0
        i = vals[-1] if len(vals) == 3 or e.name in ("zext", "sext") else 0
        if e.name in ("zext", "sext"):
            b = 0
        v = ins.sem(self.kernel, a, b, i)
        return self.kernel.bound(v, ins.policy)[0]

    # ---------------------------------------------------------------- fx
    def fx_value(self, e: A.Call) -> int:
        if len(e.args) != 2:
            raise err("E0207", f"'fx' takes 2 arguments (value, frac_bits), got "
                               f"{len(e.args)}", e.span)
        bits = self.const_value(e.args[1])
        if bits is None:
            raise err("E0310", "the fraction bits of fx(...) must be a constant expression",
                      e.args[1].span)
        if not 0 <= bits <= 2 * self.profile.state_bits:
            raise err("E0302", f"fx: fraction bits {bits} are outside "
                               f"[0, {2 * self.profile.state_bits}]", e.args[1].span)
        q = self.rational_value(e.args[0]) * (1 << bits)
        n = abs(q)
        r = int(n + Fraction(1, 2))          # floor(|q| + 1/2): ties away from zero
        return self._check_size(-r if q < 0 else r, e)

    def rational_value(self, e: A.Expr) -> Fraction:
        """The exact rational value of fx's first argument."""
        if isinstance(e, A.Float):
            return e.value
        if isinstance(e, A.Unary) and e.op == "-":
            return -self.rational_value(e.operand)
        if isinstance(e, A.Binary) and e.op in ("+", "-", "*"):
            a, b = self.rational_value(e.left), self.rational_value(e.right)
            v = a + b if e.op == "+" else a - b if e.op == "-" else a * b
            if abs(v.numerator).bit_length() > MAX_CONST_BITS or \
                    v.denominator.bit_length() > MAX_CONST_BITS:
                raise err("E0307", "constant expression overflows", e.span)
            return v
        v = self.const_value(e)
        if v is None:
            raise err("E0310", "the value of fx(...) must be a constant expression", e.span)
        return Fraction(v)

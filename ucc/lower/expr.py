"""Lowering of expressions (to values in registers) and of conditions (to branches)."""
from __future__ import annotations

from ..check.codes import err
from ..check.unsupported import TRANSCENDENTAL
from ..diag import did_you_mean
from ..isa.encoding import operand_range
from ..syntax import ast as A
from .consts import ALL_BUILTINS, BUILTINS, STMT_BUILTINS
from .scope import Silent

ARITH = {"+": "add", "-": "sub", "*": "mul", "&": "and", "|": "or", "^": "xor",
         "<<": "sll", ">>": "sra"}
IMM = {"+": "addi", "&": "andi", "|": "ori", "^": "xori", "<<": "slli", ">>": "srai"}
COMMUTATIVE = {"+", "&", "|", "^", "*"}
COMPARE = {"==", "!=", "<", "<=", ">", ">="}
NEGATE = {"==": "!=", "!=": "==", "<": ">=", ">=": "<", ">": "<=", "<=": ">"}
# comparison -> (branch mnemonic, swap operands) taken when the comparison holds
BRANCH = {"==": ("beq", False), "!=": ("bne", False), "<": ("blt", False),
          ">=": ("bge", False), ">": ("blt", True), "<=": ("bge", True)}
ZERO_BRANCH = {"==": "bz", "!=": "bnz", "<": "bltz", ">=": "bgez"}
SETCC = {"==": ("seq", False), "!=": ("sne", False), "<": ("slt", False),
         "<=": ("sle", False), ">": ("slt", True), ">=": ("sle", True)}


class ExprMixin:
    # ---------------------------------------------------------------- helpers
    def fits(self, kind: str, v: int) -> bool:
        lo, hi = operand_range(kind, self.profile)
        return lo <= v <= hi

    def load_const(self, r: int, v: int, e: A.Expr) -> None:
        lo, hi = self.profile.state_range
        if not lo <= v <= hi:
            raise err("E0307", f"constant {v} does not fit the {self.profile.state_bits}-bit "
                               f"registers ({lo}..{hi})", e.span)
        if self.fits("wimm", v):
            self.emit("ldi", [r, v], e.span)
            return
        ib = self.profile.imm_bits
        hi_part = (v >> ib) & ((1 << (self.profile.state_bits - ib)) - 1)
        lo_part = v & ((1 << ib) - 1)
        self.emit("lui", [r, hi_part], e.span)
        if lo_part:
            self.emit("ori", [r, r, lo_part], e.span)

    def target(self, dest: int | None, e: A.Expr, what: str = "an intermediate value") -> int:
        return dest if dest is not None else self.ra.alloc(e.span, what)

    def release(self, r: int, owned: bool) -> None:
        if owned:
            self.ra.release(r)

    def sh_const(self, e: A.Expr, what: str) -> int:
        v = self.const_value(e)
        if v is None:
            raise err("E0310", f"{what} must be a constant expression", e.span)
        lo, hi = operand_range("sh", self.profile)
        if not lo <= v <= hi:
            raise err("E0302", f"{what} = {v} is outside [{lo}, {hi}]", e.span)
        return v

    def name_sym(self, e: A.Name):
        s = self.scopes.lookup(e.id)
        if s is None:
            raise err("E0202", f"unknown name '{e.id}'", e.span,
                      did_you_mean(e.id, self.scopes.visible_names()))
        if s.kind == "poison":
            raise Silent()
        if s.kind == "reg" and s.reg >= self.profile.registers:
            raise err("E0302", f"register {e.id} does not exist: the {self.profile.name} "
                               f"profile has r0..r{self.profile.registers - 1}", e.span)
        return s

    def pair(self, left: A.Expr, right: A.Expr) -> tuple[int, bool, int, bool]:
        """Evaluate two operands left to right.  If evaluating the right one may write
        registers (an inline fn with side effects), the left value is copied first."""
        a, ao = self.value(left)
        if not ao and self.has_side_effects(right):
            t = self.ra.alloc(left.span, "a saved operand")
            self.emit("mov", [t, a], left.span)
            a, ao = t, True
        b, bo = self.value(right)
        return a, ao, b, bo

    def has_side_effects(self, e: A.Expr) -> bool:
        if isinstance(e, A.Call):
            s = self.scopes.lookup(e.name)
            if s is not None and s.kind == "fn" and self.writes_outside(s.decl):
                return True
            return any(self.has_side_effects(a) for a in e.args)
        if isinstance(e, A.Unary):
            return self.has_side_effects(e.operand)
        if isinstance(e, A.Binary):
            return self.has_side_effects(e.left) or self.has_side_effects(e.right)
        return False

    # ---------------------------------------------------------------- values
    def value(self, e: A.Expr, dest: int | None = None) -> tuple[int, bool]:
        """Evaluate ``e`` into a register (``dest`` if given).  Returns (register, owned):
        owned registers are temporaries the caller must release."""
        c = self.const_value(e)
        if c is not None:
            r = self.target(dest, e, "a constant")
            self.load_const(r, c, e)
            return r, dest is None
        if isinstance(e, A.Name):
            s = self.name_sym(e)
            if s.kind in ("state", "param", "let", "reg"):
                if dest is None:
                    return s.reg, False
                if dest != s.reg:
                    self.emit("mov", [dest, s.reg], e.span)
                return dest, False
            if s.kind == "in":
                r = self.target(dest, e, f"input port '{e.id}'")
                self.emit("rdin", [r, s.index], e.span)
                return r, dest is None
            if s.kind == "out":
                raise err("E0208", f"output port '{e.id}' cannot be read", e.span,
                          "send a value with send(port, value)")
            raise err("E0208", f"{s.what()} '{e.id}' is not a value", e.span,
                      f"call it: {e.id}(...)" if s.kind == "fn" else "")
        if isinstance(e, A.Unary):
            if e.op == "!":
                return self.cond_value(e, dest)
            a, ao = self.value(e.operand)
            self.release(a, ao)
            r = self.target(dest, e)
            self.emit("neg" if e.op == "-" else "not", [r, a], e.span)
            return r, dest is None
        if isinstance(e, A.Binary):
            if e.op in ("&&", "||"):
                return self.cond_value(e, dest)
            if e.op in COMPARE:
                return self.compare_value(e, dest)
            if e.op in ("/", "%"):
                raise Silent()
            return self.arith(e, dest)
        if isinstance(e, A.Call):
            return self.call_value(e, dest)
        if isinstance(e, A.Float):
            raise Silent()
        raise err("E0101", "unexpected expression", e.span)   # pragma: no cover

    def arith(self, e: A.Binary, dest: int | None) -> tuple[int, bool]:
        op, left, right = e.op, e.left, e.right
        lc, rc = self.const_value(left), self.const_value(right)
        if lc is not None and op in COMMUTATIVE:
            left, right, lc, rc = right, left, rc, lc
        flags = ("unrounded-shr",) if op == ">>" else ()
        if rc is not None:
            if op in ("<<", ">>"):
                lo, hi = operand_range("sh", self.profile)
                if not lo <= rc <= hi:
                    raise err("E0302", f"shift amount {rc} is outside [{lo}, {hi}]",
                              right.span)
            imm = IMM.get(op)
            v = rc
            if op == "-":
                imm, v = "addi", -rc
            if imm is not None:
                kind = next(k for k in self.isa[imm].operands if k in
                            ("simm", "uimm", "sh"))
                if self.fits(kind, v):
                    a, ao = self.value(left)
                    self.release(a, ao)
                    r = self.target(dest, e)
                    self.emit(imm, [r, a, v], e.span, flags)
                    return r, dest is None
        a, ao, b, bo = self.pair(left, right)
        self.release(a, ao)
        self.release(b, bo)
        r = self.target(dest, e)
        self.emit(ARITH[op], [r, a, b], e.span, flags)
        return r, dest is None

    def compare_value(self, e: A.Binary, dest: int | None) -> tuple[int, bool]:
        rc = self.const_value(e.right)
        if e.op in ("<", "<=") and rc is not None:
            v = rc if e.op == "<" else rc + 1
            if self.fits("simm", v):
                a, ao = self.value(e.left)
                self.release(a, ao)
                r = self.target(dest, e)
                self.emit("slti", [r, a, v], e.span)
                return r, dest is None
        mn, swap = SETCC[e.op]
        a, ao, b, bo = self.pair(e.left, e.right)
        self.release(a, ao)
        self.release(b, bo)
        r = self.target(dest, e)
        self.emit(mn, [r, b, a] if swap else [r, a, b], e.span)
        return r, dest is None

    def cond_value(self, e: A.Expr, dest: int | None) -> tuple[int, bool]:
        if isinstance(e, A.Unary) and e.op == "!" and not self.is_condition(e.operand):
            a, ao = self.value(e.operand)
            z = self.ra.alloc(e.span, "the constant 0")
            self.emit("ldi", [z, 0], e.span)
            self.release(a, ao)
            self.ra.release(z)
            r = self.target(dest, e)
            self.emit("seq", [r, a, z], e.span)
            return r, dest is None
        r = self.target(dest, e, "a condition's value")
        if dest is None:        # a fresh register: the condition cannot read it
            skip = self.new_label()
            self.emit("ldi", [r, 0], e.span)
            self.branch(e, skip, False)
            self.emit("ldi", [r, 1], e.span)
            self.place(skip, e.span)
            return r, True
        false, done = self.new_label(), self.new_label()
        self.branch(e, false, False)
        self.emit("ldi", [r, 1], e.span)
        self.emit("jmp", [done], e.span)
        self.place(false, e.span)
        self.emit("ldi", [r, 0], e.span)
        self.place(done, e.span)
        return r, dest is None

    @staticmethod
    def is_condition(e: A.Expr) -> bool:
        return (isinstance(e, A.Binary) and e.op in COMPARE | {"&&", "||"}) or \
            (isinstance(e, A.Unary) and e.op == "!")

    # ---------------------------------------------------------------- conditions
    def branch(self, e: A.Expr, label: str, when: bool) -> None:
        """Jump to ``label`` if the truth of ``e`` equals ``when``; else fall through."""
        c = self.const_value(e)
        if c is not None:
            if bool(c) == when:
                self.emit("jmp", [label], e.span)
            return
        if isinstance(e, A.Unary) and e.op == "!":
            self.branch(e.operand, label, not when)
            return
        if isinstance(e, A.Binary) and e.op in ("&&", "||"):
            if (e.op == "&&") != when:        # && false, || true: either side decides
                self.branch(e.left, label, when)
                self.branch(e.right, label, when)
            else:
                skip = self.new_label()
                self.branch(e.left, skip, not when)
                self.branch(e.right, label, when)
                self.place(skip, e.span)
            return
        if isinstance(e, A.Binary) and e.op in COMPARE:
            op = e.op if when else NEGATE[e.op]
            left, right = e.left, e.right
            if self.const_value(left) == 0 and self.const_value(right) is None:
                left, right = right, left
                op = {"<": ">", ">": "<", "<=": ">=", ">=": "<="}.get(op, op)
            if self.const_value(right) == 0 and op in ZERO_BRANCH:
                a, ao = self.value(left)
                self.release(a, ao)
                self.emit(ZERO_BRANCH[op], [a, label], e.span)
                return
            mn, swap = BRANCH[op]
            a, ao, b, bo = self.pair(left, right)
            self.release(a, ao)
            self.release(b, bo)
            self.emit(mn, [b, a, label] if swap else [a, b, label], e.span)
            return
        a, ao = self.value(e)
        self.release(a, ao)
        self.emit("bnz" if when else "bz", [a, label], e.span)

    # ---------------------------------------------------------------- calls
    def call_value(self, e: A.Call, dest: int | None) -> tuple[int, bool]:
        name = e.name
        if name in BUILTINS:
            return self.builtin(e, dest)
        if name in STMT_BUILTINS:
            raise err("E0209", f"'{name}' returns no value", e.span,
                      f"call {name}(...) as a statement")
        if name == "fx":
            raise Silent()     # const_value already handled (or reported) it
        s = self.scopes.lookup(name)
        if s is not None and s.kind == "fn":
            r = self.inline_call(e, want=True, dest=dest)
            return r
        if name.lower() in TRANSCENDENTAL:
            raise Silent()     # E0503, reported by ucc.check.unsupported
        if s is not None:
            raise err("E0208", f"{s.what()} '{name}' is not a function", e.name_span)
        fns = [n for n, s in self.scopes.globals.items() if s.kind == "fn"]
        raise err("E0205", f"unknown function '{name}'", e.name_span,
                  did_you_mean(name, sorted(ALL_BUILTINS) + fns))

    def builtin(self, e: A.Call, dest: int | None) -> tuple[int, bool]:
        mn, arity, _ = BUILTINS[e.name]
        if len(e.args) != arity:
            raise err("E0207", f"'{e.name}' takes {arity} argument(s), got {len(e.args)}",
                      e.span)
        args = e.args
        if e.name in ("mulsh", "mulshr"):
            sh = self.sh_const(args[2], f"the shift of {e.name}")
            a, ao, b, bo = self.pair(args[0], args[1])
            self.release(a, ao)
            self.release(b, bo)
            r = self.target(dest, e)
            self.emit(mn, [r, a, b, sh], e.span)
            return r, dest is None
        if e.name in ("zext", "sext"):
            n = self.sh_const(args[1], f"the bit count of {e.name}")
            a, ao = self.value(args[0])
            self.release(a, ao)
            r = self.target(dest, e)
            self.emit(mn, [r, a, n], e.span)
            return r, dest is None
        if e.name in ("shr_floor", "shr_round") and self.const_value(args[1]) is not None:
            n = self.sh_const(args[1], "the shift amount")
            a, ao = self.value(args[0])
            self.release(a, ao)
            r = self.target(dest, e)
            self.emit("srai" if e.name == "shr_floor" else "srari", [r, a, n], e.span)
            return r, dest is None
        if e.name in ("sat_add", "sat_sub"):
            c = self.const_value(args[1])
            if c is not None and e.name == "sat_sub":
                c = -c
            if c is not None and self.fits("simm", c):
                a, ao = self.value(args[0])
                self.release(a, ao)
                r = self.target(dest, e)
                self.emit("addsi", [r, a, c], e.span)
                return r, dest is None
        if arity == 1:
            a, ao = self.value(args[0])
            self.release(a, ao)
            r = self.target(dest, e)
            self.emit(mn, [r, a], e.span)
            return r, dest is None
        a, ao, b, bo = self.pair(args[0], args[1])
        self.release(a, ao)
        self.release(b, bo)
        r = self.target(dest, e)
        self.emit(mn, [r, a, b], e.span)
        return r, dest is None

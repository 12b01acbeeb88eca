"""Learning rules: parse sum-of-products strings into exact, order-free terms.

``dt = 2*u0*y1 - u0*t`` becomes a :class:`Rule` with target ``t`` and a list of
:class:`Term` (a rational coefficient and a tuple of variable names).  The grammar is
``ucc/grammar/rule.lark``; semantics are in ``docs/learning.md``.  Errors are
diagnostics whose column points inside the rule string.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cached_property, lru_cache
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING

from ucc.diag import DiagnosticError, Span, did_you_mean, error
from ucc.profile import Profile

if TYPE_CHECKING:                  # imported lazily at run time (see parser())
    import lark

GRAMMAR = Path(__file__).resolve().parent.parent / "ucc" / "grammar" / "rule.lark"
_PARSER: lark.Lark | None = None

TARGETS = {"dt": "t", "dd": "d", "dw": "w"}
ORDER = {"t": 0, "d": 1, "w": 2}   # a connection's rules apply tag, delay, weight
DEPENDENCIES = ("x0", "y0")       # and uK: the event a product is evaluated at
TRACE_NAMES = ("x1", "x2", "y1", "y2", "y3")     # traces the learning engine can keep
# a bracketed factor: (v + C), (v - C), sgn(v), sgn(v + C)
FACTOR = re.compile(r"(sgn)?\((\w+)(?:([+-])(\d+))?\)")
MAX_U = 30            # uK for K = 0..MAX_U
MAX_EXP = 30          # |K| in 2^K
MAX_CONST = 1 << 12   # |C| in (v + C) and sgn(v + C)
MAX_EPOCH = 63        # t_epoch: Lava's 6-bit within-epoch time
MAX_TAU = 4095        # a trace's decay time constant


def parser() -> lark.Lark:
    global _PARSER
    import lark       # here, not at the top: a network whose rules are cached needs no lark
    if _PARSER is None:
        try:
            import importlib.resources as ir
            text = (ir.files("ucc") / "grammar" / "rule.lark").read_text(encoding="utf-8")
        except (FileNotFoundError, ModuleNotFoundError, OSError):
            text = GRAMMAR.read_text(encoding="utf-8")
        _PARSER = lark.Lark(text, parser="lalr", propagate_positions=True)
    return _PARSER


@lru_cache(maxsize=4096)
def factor_parts(factor: str) -> tuple[str, int, bool]:
    """A factor's (variable, constant added, whether it is a sign): ``y1`` -> ("y1", 0,
    False), ``(x1-3)`` -> ("x1", -3, False), ``sgn(w+2)`` -> ("w", 2, True)."""
    m = FACTOR.fullmatch(factor)
    if m is None:
        return factor, 0, False
    c = int(m.group(4) or 0)
    return m.group(2), -c if m.group(3) == "-" else c, m.group(1) is not None


@dataclass(frozen=True)
class Term:
    coef: Fraction
    vars: tuple[str, ...]      # factors, sorted; e.g. ("u0", "y1"), ("(x1-3)", "y0")
    dep: str = ""              # the product's dependency: x0, y0, uK, or "" (none)

    def __str__(self) -> str:
        c = self.coef
        head = str(c.numerator) if c.denominator == 1 else f"{c.numerator}/{c.denominator}"
        return "*".join([head, *self.vars])


@dataclass(frozen=True)
class Rule:
    target: str                # "t" (tag), "d" (delay) or "w" (weight)
    terms: tuple[Term, ...]
    text: str

    @cached_property
    def denominator_bits(self) -> int:
        """D such that every coefficient times 2^D is an integer."""
        d = 0
        for t in self.terms:
            d = max(d, t.coef.denominator.bit_length() - 1)
        return d

    @cached_property
    def scaled(self) -> tuple[tuple[int, tuple[str, ...], str], ...]:
        """(coefficient times 2^D, factors, dependency) of every term: integers."""
        d = self.denominator_bits
        out = []
        for t in self.terms:
            c = t.coef * (1 << d)
            if c.denominator != 1:
                raise ValueError(f"rule {self.text!r}: a coefficient is not an integer at 2^{d}")
            out.append((int(c), t.vars, t.dep))
        return tuple(out)

    def variables(self) -> set[str]:
        """The variables the rule reads (a bracketed factor's variable, not the factor)."""
        return {factor_parts(v)[0] for t in self.terms for v in t.vars}

    def epochs(self) -> set[int]:
        """The K of every uK the rule reads."""
        return {int(v[1:]) for v in self.variables() if v[0] == "u"}

    def worst_total(self, profile: Profile) -> int:
        """The largest magnitude of the exact sum of products scaled by 2^D."""
        d = self.denominator_bits
        worst = 0
        for t in self.terms:
            m = abs(t.coef * (1 << d))
            for v in t.vars:
                m *= factor_bound(v, profile)
            worst += int(m)
        return worst


def variable_names(profile: Profile) -> list[str]:
    return ["x0", "x1", "x2", "y0", "t", "w", "d"] + \
        [f"y{k}" for k in range(1, profile.traces + 1)] + [f"u{k}" for k in range(0, 10)] + \
        ["sgn"]


def var_bound(name: str, profile: Profile) -> int:
    """The largest magnitude a variable can take (for the exactness check)."""
    if name in ("x0", "y0") or name.startswith("u"):
        return 1
    if name == "t":
        return 1 << (profile.tag_bits - 1)
    if name == "w":
        return 1 << (profile.weight_bits - 1)
    if name == "d":
        return (1 << profile.delay_bits) - 1
    return 1 << profile.trace_bits          # a program trace (signed) or a spike trace


def factor_bound(factor: str, profile: Profile) -> int:
    """The largest magnitude a factor (a variable, (v + C) or sgn(v + C)) can take."""
    v, c, sign = factor_parts(factor)
    return 1 if sign else var_bound(v, profile) + abs(c)


def _check_var(name: str, profile: Profile) -> str | None:
    """None if ``name`` is a valid rule variable, else an error message."""
    if name in ("x0", "x1", "x2", "y0", "t", "w", "d"):
        return None
    if name[0] == "x" and name[1:].isdigit():
        return f"pre-synaptic trace '{name}' does not exist: Loihi has x1 and x2 " \
               f"(and the dependency x0)"
    if name[0] == "y" and name[1:].isdigit():
        k = int(name[1:])
        if 1 <= k <= profile.traces and name == f"y{k}":
            return None
        return f"post-synaptic trace '{name}' does not exist: the {profile.name} profile " \
               f"has y1..y{profile.traces} (and the dependency y0)"
    if name[0] == "u" and name[1:].isdigit():
        k = int(name[1:])
        if name == f"u{k}" and 0 <= k <= MAX_U:
            return None
        return f"'{name}': uK needs 0 <= K <= {MAX_U} (written without leading zeros)"
    return f"unknown variable '{name}'"


def parse_rule(text: str, profile: Profile, span_of=None) -> Rule:
    """Parse one rule string.  ``span_of(i)`` maps a character index to a Span (default:
    a span in '<rule>' line 1)."""
    if span_of is None:
        def span_of(i: int) -> Span:
            return Span("<rule>", 1, i + 1)

    def fail(msg: str, col0: int, *notes: str) -> DiagnosticError:
        return error("E1401", f"learning rule: {msg}", span_of(col0), *notes)

    import lark
    try:
        tree = parser().parse(text)
    except lark.UnexpectedCharacters as e:
        ch = text[e.pos_in_stream] if e.pos_in_stream < len(text) else ""
        note = ""
        if ch == ".":
            note = "literals are integers or powers of two such as 2^-3"
        raise fail(f"unexpected character {ch!r}", e.pos_in_stream, note) from None
    except lark.UnexpectedToken as e:
        pos = e.token.start_pos if e.token.start_pos is not None else len(text)
        if e.token.type == "$END":
            raise fail("the rule ends too early", len(text),
                       "a rule looks like 'dw = 2^-1*x0*t'") from None
        note = ""
        if e.token.type == "NAME" and pos > 0 and text[pos - 1].isdigit():
            note = "write products with '*', e.g. 2*u0"
        raise fail(f"unexpected {e.token.value!r}", pos, note) from None
    except lark.UnexpectedInput as e:  # pragma: no cover - other lark errors
        raise fail(str(e).splitlines()[0], getattr(e, "pos_in_stream", 0) or 0) from None

    target_tok = tree.children[0]
    tname = str(target_tok)
    if tname not in TARGETS:
        raise fail(f"unknown rule target '{tname}' (Lava's targets are dw, dt and dd)",
                   target_tok.start_pos, did_you_mean(tname, list(TARGETS)))
    sum_tree = tree.children[1]
    acc: dict[tuple[str, tuple[str, ...]], Fraction] = {}
    sign = 1
    for child in sum_tree.children:
        if isinstance(child, lark.Token):        # ADDOP between terms
            sign = -1 if child == "-" else 1
            continue
        if child.data == "first":
            parts = child.children
            if len(parts) == 2:
                sign = -1 if parts[0] == "-" else 1
            term = parts[-1]
        else:
            term = child
        coef = Fraction(sign)
        names: list[str] = []
        dep = ""
        for f in term.children:
            if f.data == "literal":                # 3, (3), (-3)
                coef *= int(f.children[-1]) * (-1 if f.children[0] == "-" else 1)
            elif f.data == "power":
                base, exp = f.children
                if int(base) != 2:
                    raise fail(f"only powers of two may be written with '^' (got {base}^...)",
                               base.start_pos)
                k = int(exp)
                if abs(k) > MAX_EXP:
                    raise fail(f"exponent {k} is outside [-{MAX_EXP}, {MAX_EXP}]",
                               exp.start_pos)
                coef *= Fraction(2) ** k
            else:
                tok = f.children[0]
                msg = _check_var(str(tok), profile)
                if msg:
                    raise fail(msg, tok.start_pos,
                               did_you_mean(str(tok), variable_names(profile)))
                name = str(tok)
                if f.data == "variable":
                    if not dep and (name in DEPENDENCIES or name[0] == "u"):
                        dep = name                # the first dependency written
                    names.append(name)
                    continue
                const = 0
                if len(f.children) == 3:
                    const = int(f.children[2]) * (-1 if f.children[1] == "-" else 1)
                    if abs(const) > MAX_CONST:
                        raise fail(f"constant {const} is outside [-{MAX_CONST}, "
                                   f"{MAX_CONST}]", f.children[2].start_pos)
                if f.data == "bracket" and const == 0:
                    names.append(name)            # (v) is v
                    continue
                tail = "" if const == 0 else f"{const:+d}"
                names.append(f"sgn({name}{tail})" if f.data == "sgn" else f"({name}{tail})")
        key = (dep, tuple(sorted(names)))
        acc[key] = acc.get(key, Fraction(0)) + coef
        sign = 1
    terms = tuple(Term(c, v, dep) for (dep, v), c in sorted(acc.items(), key=lambda kv: (kv[0][1], kv[0][0]))
                  if c != 0)
    rule = Rule(TARGETS[tname], terms, text)
    # exactness: the batched engine evaluates sum(coef * 2^D * prod(vars)) in int64
    if rule.worst_total(profile) >= (1 << 60):
        raise fail("the rule's products are too large to evaluate exactly", 0,
                   "use fewer factors or smaller coefficients")
    return rule

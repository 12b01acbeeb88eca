"""Initial-register expressions: how a per-agent seed reaches registers.

An ``init`` (or ``params``) value in net.yaml may be a string: an integer expression over

* ``seed``  – the agent's seed (agent k of a run with ``--seed S`` has seed S+k),
* ``agent`` – the agent index k (0-based),
* ``i``     – the neuron index inside the population, ``n`` – the population size,

with integer literals and ``+ - * // % ** << >> & | ^ ~`` and parentheses.  It is
evaluated exactly (Python integers) per agent and neuron, then reduced modulo
2^state_bits into the signed register range (seeds are hash-like, so wrap-around is the
intent).  Example: ``"(seed * 65793 + i * 4282663) % 8388608"``.

The work is bounded before any is done: an expression has at most ``MAX_CHARS``
characters, and every value it can build at most ``MAX_BITS`` bits, judged from the
expression alone with each name below 2^64 (``compile_expr`` refuses the first operation
that could go beyond, with its column), so evaluating it takes microseconds per value
whatever the seeds.
"""
from __future__ import annotations

import ast

import numpy as np

NAMES = ("seed", "agent", "i", "n")
NAME_BITS = 64          # every name's value is below 2^64 (evaluate checks the seeds)
MAX_BITS = 256          # the largest integer an expression may build, in bits
MAX_CHARS = 1000
_BINOPS = (ast.Add, ast.Sub, ast.Mult, ast.FloorDiv, ast.Mod, ast.Pow, ast.LShift,
           ast.RShift, ast.BitAnd, ast.BitOr, ast.BitXor)
_UNOPS = (ast.USub, ast.UAdd, ast.Invert)


class InitExprError(Exception):
    def __init__(self, message: str, col: int):
        super().__init__(message)
        self.col = col            # 0-based character index in the expression


def _bits(node) -> int:
    """An upper bound on the bit length of any value ``node`` can take (names < 2^64);
    raises InitExprError at the first operation whose bound exceeds MAX_BITS."""
    if isinstance(node, ast.Expression):
        return _bits(node.body)
    if isinstance(node, ast.Constant):
        bound = abs(node.value).bit_length()
    elif isinstance(node, ast.Name):
        bound = NAME_BITS
    elif isinstance(node, ast.UnaryOp):
        bound = _bits(node.operand) + 1
    else:
        a, op = _bits(node.left), node.op
        if isinstance(op, ast.Pow):             # the exponent is a literal in [0, 64]
            bound = a * node.right.value if node.right.value else 1
        elif isinstance(op, ast.LShift):
            bound = a + node.right.value
        else:
            b = _bits(node.right)
            bound = (max(a, b) + 1 if isinstance(op, (ast.Add, ast.Sub)) else
                     a + b if isinstance(op, ast.Mult) else
                     min(a, b) if isinstance(op, (ast.Mod, ast.BitAnd)) else
                     a if isinstance(op, (ast.FloorDiv, ast.RShift)) else max(a, b))
    if bound > MAX_BITS:
        raise InitExprError(f"this can build an integer of up to {bound:,} bits; an init "
                            f"expression may build at most {MAX_BITS} (registers hold at "
                            f"most 64)", getattr(node, "col_offset", 0))
    return bound


def compile_expr(text: str):
    """Check and compile an expression; raises InitExprError with a column."""
    if len(text) > MAX_CHARS:
        raise InitExprError(f"the expression has {len(text):,} characters; at most "
                            f"{MAX_CHARS:,} are allowed", MAX_CHARS)
    try:
        tree = ast.parse(text.strip() and text, mode="eval")
    except SyntaxError as e:
        raise InitExprError(f"not an integer expression: {e.msg}",
                            max((e.offset or 1) - 1, 0)) from None
    except (RecursionError, MemoryError):
        raise InitExprError("the expression is nested too deeply", 0) from None
    for node in ast.walk(tree):
        col = getattr(node, "col_offset", 0)
        if isinstance(node, (ast.Expression, ast.Load)) or isinstance(node, _BINOPS + _UNOPS):
            continue
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, (ast.Pow, ast.LShift)):
                r = node.right
                if not (isinstance(r, ast.Constant) and isinstance(r.value, int)
                        and 0 <= r.value <= 64):
                    raise InitExprError("the right operand of ** and << must be a literal "
                                        "in [0, 64]", getattr(r, "col_offset", col))
            if not isinstance(node.op, _BINOPS):
                raise InitExprError("operator not allowed (integers only: "
                                    "+ - * // % ** << >> & | ^ ~)", col)
            continue
        if isinstance(node, ast.UnaryOp):
            if not isinstance(node.op, _UNOPS):
                raise InitExprError("operator not allowed", col)
            continue
        if isinstance(node, ast.Constant):
            if not isinstance(node.value, int) or isinstance(node.value, bool):
                raise InitExprError(f"only integer literals are allowed, got {node.value!r}",
                                    col)
            continue
        if isinstance(node, ast.Name):
            if node.id not in NAMES:
                raise InitExprError(f"unknown name '{node.id}' (known: {', '.join(NAMES)})",
                                    col)
            continue
        raise InitExprError(f"not allowed in an init expression: {type(node).__name__}", col)
    _bits(tree)
    return compile(tree, "<init>", "eval")


def evaluate(code, seeds: np.ndarray, size: int, bits: int) -> np.ndarray:
    """Evaluate for all agents and neurons: (agents, size) int64, wrapped to ``bits``."""
    agents = len(seeds)
    big = [int(s) for s in seeds if not 0 <= int(s) < 1 << NAME_BITS]
    if big:
        raise InitExprError(f"seed {big[0]} is outside 0 .. 2^{NAME_BITS} - 1", 0)
    env = {
        "seed": np.array([int(s) for s in seeds], dtype=object).reshape(agents, 1),
        "agent": np.arange(agents, dtype=object).reshape(agents, 1),
        "i": np.arange(size, dtype=object).reshape(1, size),
        "n": size,
    }
    try:
        v = eval(code, {"__builtins__": {}}, env)   # noqa: S307 - checked AST, ints only
    except (ZeroDivisionError, OverflowError, ValueError, MemoryError) as e:
        raise InitExprError(f"cannot evaluate: {e}", 0) from None
    v = np.broadcast_to(np.asarray(v, dtype=object), (agents, size))
    half = 1 << (bits - 1)
    full = 1 << bits
    # Python integers element by element (object arrays), then exact int64
    return ((v + half) % full - half).astype(np.int64)

"""Initial-register expressions: how a per-agent seed reaches registers.

An ``init`` (or ``params``) value in net.yaml may be a string: an integer expression over

* ``seed``  – the agent's seed (agent k of a run with ``--seed S`` has seed S+k),
* ``agent`` – the agent index k (0-based),
* ``i``     – the neuron index inside the population, ``n`` – the population size,

with integer literals and ``+ - * // % ** << >> & | ^ ~`` and parentheses.  It is
evaluated exactly (Python integers) per agent and neuron, then reduced modulo
2^state_bits into the signed register range (seeds are hash-like, so wrap-around is the
intent).  Example: ``"(seed * 65793 + i * 4282663) % 8388608"``.
"""
from __future__ import annotations

import ast

import numpy as np

NAMES = ("seed", "agent", "i", "n")
_BINOPS = (ast.Add, ast.Sub, ast.Mult, ast.FloorDiv, ast.Mod, ast.Pow, ast.LShift,
           ast.RShift, ast.BitAnd, ast.BitOr, ast.BitXor)
_UNOPS = (ast.USub, ast.UAdd, ast.Invert)


class InitExprError(Exception):
    def __init__(self, message: str, col: int):
        super().__init__(message)
        self.col = col            # 0-based character index in the expression


def compile_expr(text: str):
    """Check and compile an expression; raises InitExprError with a column."""
    try:
        tree = ast.parse(text.strip() and text, mode="eval")
    except SyntaxError as e:
        raise InitExprError(f"not an integer expression: {e.msg}",
                            max((e.offset or 1) - 1, 0)) from None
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
    return compile(tree, "<init>", "eval")


def evaluate(code, seeds: np.ndarray, size: int, bits: int) -> np.ndarray:
    """Evaluate for all agents and neurons: (agents, size) int64, wrapped to ``bits``."""
    agents = len(seeds)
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

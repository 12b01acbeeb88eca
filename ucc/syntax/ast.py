"""The .uc abstract syntax tree.  Every node carries the :class:`~ucc.diag.Span` of the
source text it came from; checks and lowering report against these spans."""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from fractions import Fraction
from typing import Iterator

from ..diag import Span


@dataclass
class Node:
    span: Span


# ---------------------------------------------------------------- expressions
@dataclass
class Expr(Node):
    pass


@dataclass
class Num(Expr):
    value: int


@dataclass
class Float(Expr):
    text: str
    value: Fraction


@dataclass
class Name(Expr):
    id: str


@dataclass
class Unary(Expr):
    op: str
    operand: Expr
    op_span: Span


@dataclass
class Binary(Expr):
    op: str
    left: Expr
    right: Expr
    op_span: Span


@dataclass
class Call(Expr):
    name: str
    args: list[Expr]
    name_span: Span


# ---------------------------------------------------------------- statements
@dataclass
class Stmt(Node):
    pass


@dataclass
class Block(Node):
    stmts: list[Stmt] = field(default_factory=list)


@dataclass
class LabelDef(Stmt):
    name: str


@dataclass
class Let(Stmt):
    name: str
    name_span: Span
    value: Expr


@dataclass
class Assign(Stmt):
    name: str
    name_span: Span
    value: Expr


@dataclass
class If(Stmt):
    arms: list[tuple[Expr, Block]]
    orelse: Block | None


@dataclass
class CallStmt(Stmt):
    call: Call


@dataclass
class Raw(Stmt):
    mnemonic: str
    mnem_span: Span
    operands: list[Expr]


@dataclass
class Return(Stmt):
    value: Expr


@dataclass
class End(Stmt):
    pass


# ---------------------------------------------------------------- declarations
@dataclass
class Decl(Node):
    pass


@dataclass
class TypeName(Node):
    name: str


@dataclass
class RangeType(Node):
    lo: Expr
    hi: Expr


@dataclass
class NeuronDecl(Decl):
    name: str
    name_span: Span


@dataclass
class PortDecl(Decl):
    direction: str              # "in" | "out"
    name: str
    name_span: Span
    vtype: TypeName | RangeType | None


@dataclass
class RegDecl(Decl):
    kind: str                   # "state" | "param"
    name: str
    name_span: Span
    vtype: TypeName | RangeType | None
    init: Expr | None


@dataclass
class ConstDecl(Decl):
    name: str
    name_span: Span
    value: Expr


@dataclass
class FnDecl(Decl):
    name: str
    name_span: Span
    params: list[tuple[str, Span]]
    body: Block
    file: str = ""


@dataclass
class Include(Decl):
    path: str
    path_span: Span
    library: bool = False        # <name.uc>: the search path only


@dataclass
class Module(Node):
    path: str
    items: list[Node] = field(default_factory=list)   # Decl | Stmt, in source order
    text: str = ""


def walk(node) -> Iterator[Node]:
    """Every node in ``node`` (a node, or a list or tuple of them and of other values),
    depth first, in source order."""
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, (list, tuple)):
            stack.extend(reversed(n))
        elif isinstance(n, Node):
            yield n
            stack.extend(reversed([getattr(n, f.name) for f in fields(n)]))

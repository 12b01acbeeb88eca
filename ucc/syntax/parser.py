"""Parse .uc source text into a :class:`~ucc.syntax.ast.Module` (lark, LALR(1)).

Every failure is a :class:`~ucc.diag.DiagnosticError` with a precise span; no input
ends in a Python exception (see ``tests/frontend/test_fuzz.py``).
"""
from __future__ import annotations

import difflib
import re
import threading
from fractions import Fraction
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import (LarkError, UnexpectedCharacters, UnexpectedEOF,
                             UnexpectedInput, UnexpectedToken)

from ..check.codes import err
from ..diag import Span, did_you_mean
from . import ast as A

GRAMMAR = Path(__file__).resolve().parent.parent / "grammar" / "uc.lark"

MAX_PAREN_DEPTH = 64      # '(' nesting accepted by the post-lexer
MAX_TREE_DEPTH = 200      # parse-tree depth accepted before conversion (E0103)
MAX_LITERAL_CHARS = 80    # longer number literals cannot fit any register (E0307)
MAX_EXPONENT = 60         # |e| in a decimal literal's exponent


_STMT_END = ("_NL", "_SEMI", "LBRACE", "RBRACE")     # a statement starts after these


class PostLex:
    """Newline handling and CALLNAME retyping between the lexer and the parser."""

    always_accept = ("_NL",)

    def __init__(self, path: str):
        self.path = path
        self.open: list[Token] = []
        self.stmt: list[Token] = []
        self.prev: Token | None = None
        self.last: Token | None = None

    def process(self, stream):
        """The tokens for the parser; remembers the first two tokens of the current
        statement (``stmt``) and the last two tokens handed out (``prev``, ``last``:
        ``last`` is the one a syntax error is about), for error notes."""
        self.stmt, self.prev, self.last = [], None, None
        for tok in self._process(stream):
            if self.last is None or self.last.type in _STMT_END:
                self.stmt = []
            if len(self.stmt) < 2:
                self.stmt.append(tok)
            self.prev, self.last = self.last, tok
            yield tok

    def _process(self, stream):
        self.open = []     # the '(' tokens not closed yet (for error notes)
        depth = 0
        nl = None          # a pending (collapsed) newline
        held = None        # a NAME waiting to see whether '(' follows
        for tok in stream:
            t = tok.type
            if t == "_NL":
                if depth > 0:
                    continue
                if held is not None:
                    yield held
                    held = None
                if nl is None:
                    nl = tok
                continue
            if t == "LPAR":
                depth += 1
                self.open.append(tok)
                if depth > MAX_PAREN_DEPTH:
                    raise err("E0103", f"parentheses nested too deeply (limit "
                                       f"{MAX_PAREN_DEPTH})", _tok_span(self.path, tok))
            elif t == "RPAR":
                depth = max(0, depth - 1)
                if self.open:
                    self.open.pop()
            if nl is not None:
                if t not in ("ELSE", "LBRACE"):
                    if held is not None:
                        yield held
                        held = None
                    yield nl
                nl = None
            if held is not None:
                if t == "LPAR":
                    held = Token.new_borrow_pos("CALLNAME", held.value, held)
                yield held
                held = None
            if t == "NAME":
                held = tok
                continue
            yield tok
        if held is not None:
            yield held
        if nl is not None:
            yield nl


_PARSER: Lark | None = None


def _parser() -> Lark:
    global _PARSER
    if _PARSER is None:
        _PARSER = Lark(GRAMMAR.read_text(encoding="utf-8"), parser="lalr", lexer="basic",
                       propagate_positions=True, maybe_placeholders=True, cache=True,
                       postlex=PostLex("<unset>"))
    return _PARSER


_LEXER: Lark | None = None


def _lexer() -> Lark:
    """The grammar without the post-lexer: for :func:`lex` (the parser's own instance
    would pass its tokens through :class:`PostLex`)."""
    global _LEXER
    if _LEXER is None:
        _LEXER = Lark(GRAMMAR.read_text(encoding="utf-8"), parser="lalr", lexer="basic",
                      cache=True)
    return _LEXER


IGNORED = ("COMMENT", "BLOCK_COMMENT")     # the terminals the parser skips, besides spaces


def lex(text: str) -> list[Token]:
    """Every token of ``text``, as the grammar's lexer makes them before the post-lexer:
    comments (:data:`IGNORED`) and every newline (``_NL``) included, spaces left out,
    a name before ``(`` still a ``NAME``.  For tools that keep what the parser skips
    (``ucc fmt``, the editors' highlighters).  Text that :func:`parse` reports as E0102
    raises lark's ``UnexpectedCharacters`` here."""
    keep = {t.name for t in _lexer().terminals if not t.name.startswith("__")}
    return [t for t in _lexer().lex(text, dont_ignore=True) if t.type in keep]


def rule_symbols() -> dict[str, set[str]]:
    """rule name -> the names of the terminals and rules its expansions use."""
    out: dict[str, set[str]] = {}
    for r in _lexer().rules:
        out.setdefault(r.origin.name, set()).update(s.name for s in r.expansion)
    return out


def terminal_patterns() -> dict[str, str]:
    """name -> the Python regular expression of every named terminal of the grammar
    (string terminals escaped), in the grammar's order."""
    return {t.name: t.pattern.to_regexp() for t in _lexer().terminals
            if not t.name.startswith("__")}


def _tok_span(path: str, tok: Token) -> Span:
    line = tok.line or 1
    col = tok.column or 1
    n = max(len(str(tok.value)), 1)
    return Span(path, line, col, line, col + n)


_DESCR = {"NAME": "a name", "CALLNAME": "a function name", "INT": "an integer",
          "FLOAT": "a decimal number", "STRING": "a string", "LIBPATH": "a <library file>", "_NL": "end of line",
          "_SEMI": "';'", "$END": "end of file"}


def _describe(term: str, lark: Lark) -> str:
    if term in _DESCR:
        return _DESCR[term]
    for td in lark.terminals:
        if td.name == term:
            if td.pattern.type == "str":
                return f"'{td.pattern.value}'"
            break
    return term.lower()


def _expected(names, lark: Lark) -> str:
    first = ("')'", "'}'", "'{'", "end of line")
    items = sorted({_describe(n, lark) for n in names},
                   key=lambda d: (first.index(d) if d in first else len(first), d))
    if len(items) > 10:
        items = items[:10] + ["..."]
    return ", ".join(items) if items else "nothing"


def _eof_span(path: str, text: str) -> Span:
    lines = text.split("\n")
    while len(lines) > 1 and not lines[-1].strip():
        lines.pop()
    line = len(lines)
    col = len(lines[-1]) + 1
    return Span(path, line, col, line, col + 1)


def _found(tok: Token) -> str:
    if tok.type == "_NL":
        return "end of line"
    if tok.type == "_SEMI":
        return "';'"
    v = str(tok.value)
    if len(v) > 30:
        v = v[:30] + "..."
    return f"'{v}'"


def parse(text: str, path: str) -> A.Module:
    """Parse ``text`` (already decoded, newlines normalised) as the file ``path``."""
    with _LOCK:
        return _parse_locked(text, path)


def _parse_locked(text: str, path: str) -> A.Module:
    lark = _parser()
    try:
        tree = _run(lark, text, path)
    except UnexpectedEOF as e:
        raise err("E0106", "unexpected end of file; expected " + _expected(e.expected, lark),
                  _eof_span(path, text), _unclosed(lark, path)) from None
    except UnexpectedToken as e:
        tok = e.token
        if tok.type == "$END":
            raise err("E0106", "unexpected end of file; expected " +
                      _expected(e.expected, lark), _eof_span(path, text),
                      _unclosed(lark, path)) from None
        sp0 = tok.start_pos or 0
        if (tok.type == "SLASH" and text.startswith("/*", sp0)) or \
                (tok.type == "STAR" and sp0 > 0 and text.startswith("/*", sp0 - 1)):
            raise err("E0106", "unexpected end of file inside a block comment: this '/*' "
                      "is never closed with '*/'", _tok_span(path, tok)) from None
        hint = _word_hint(tok, set(e.expected), lark, path)
        if hint is not None:
            raise hint from None
        notes = []
        if tok.type == "EQ" and ({"EQEQ", "LBRACE", "RPAR"} & set(e.expected)):
            notes.append("'=' assigns; compare with '=='")
        opened = getattr(lark.options.postlex, "open", [])
        if opened and "RPAR" in e.expected:
            o = opened[-1]
            notes.append(f"the '(' at {path}:{o.line}:{o.column} is not closed")
        if tok.type in ("PLUS", "MINUS", "STAR", "BAR", "AMP", "CARET", "SHL", "SHR") \
                and text.startswith("=", (tok.end_pos or 0)):
            notes.append(f"there are no compound assignments: write x = x {tok.value} ...")
        if tok.type == "_NL" and ({"NAME", "INT", "LPAR"} & set(e.expected)):
            notes.append("a statement ends at the end of the line; an expression may "
                         "continue onto the next line only inside parentheses")
        raise err("E0101", f"unexpected {_found(tok)}; expected " +
                  _expected(e.expected, lark), _tok_span(path, tok), *notes) from None
    except UnexpectedCharacters as e:
        ch = text[e.pos_in_stream] if 0 <= e.pos_in_stream < len(text) else "?"
        line, col = e.line, e.column
        what = repr(ch) if ch.isprintable() else f"U+{ord(ch):04X}"
        notes = []
        if ch == "/" and text.startswith("/*", e.pos_in_stream):
            notes.append("this block comment is never closed with '*/'")
        elif ch == '"':
            notes.append("a string must end on the same line")
        elif ch == ".":
            notes.append("decimal numbers need digits on both sides of '.'")
        raise err("E0102", f"unexpected character {what}",
                  Span(path, line, col, line, col + 1), *notes) from None
    except UnexpectedInput as e:   # pragma: no cover - other lark input errors
        raise err("E0101", f"syntax error: {e}", Span(path, getattr(e, "line", 1) or 1,
                                                     getattr(e, "column", 1) or 1)) from None
    _check_depth(tree, path)
    return Converter(path).module(tree, text)


# ---------------------------------------------------------------- misspelled words
KEYWORDS = tuple(re.findall(r'^[A-Z]+: "([a-z]+)"$', GRAMMAR.read_text(encoding="utf-8"),
                            re.M))

_LOOPS = ("there are no loops: branches go forward only (a program runs to completion "
          "once per step); unroll the loop")
_ELSE_IF = "write 'else if'"
_FN = "a function is written 'inline fn name(a, b) { ... }'"
# words of other languages that are not .uc keywords, and what to write instead
FOREIGN = {
    "elif": _ELSE_IF, "elsif": _ELSE_IF, "elseif": _ELSE_IF,
    "def": _FN, "function": _FN, "func": _FN, "fun": _FN,
    "while": _LOOPS, "for": _LOOPS, "loop": _LOOPS, "do": _LOOPS, "until": _LOOPS,
    "var": "declare a temporary with 'let' (or a register kept between steps with "
           "'state')",
    "import": "write 'include \"file.uc\"'",
}
OPERATOR_WORDS = {"and": "&&", "or": "||", "not": "!"}


def _word_hint(tok: Token, expected: set[str], lark: Lark, path: str):
    """A diagnostic for a syntax error caused by a misspelled keyword or by a word of
    another language (Python's ``elif``, ``and``, a trailing ``:``), with the caret on
    the word; None when the error is something else."""
    from ..isa.table import MNEMONICS
    pl = lark.options.postlex
    stmt, prev = list(getattr(pl, "stmt", [])), getattr(pl, "prev", None)
    head = stmt[0] if stmt else None
    names = ("NAME", "CALLNAME")
    # `a and b`, `not a`: the logical operators are symbols
    for w in (tok, prev):
        if w is not None and w.type in names and str(w) in OPERATOR_WORDS and \
                w is not head:
            return err("E0101", f"'{w}' is not an operator", _tok_span(path, w),
                       f"write '{OPERATOR_WORDS[str(w)]}' for '{w}' (the logical "
                       f"operators are '&&', '||' and '!')")
    # the first word of a statement: `stat v: 0..10`, `iff v > 1 {`, `elif`, `def f()`
    if head is not None and head is not tok and head.type in names and \
            str(head) not in MNEMONICS and \
            not (len(stmt) > 1 and stmt[1].type in ("EQ", "COLON")):
        why = _not_a_keyword(str(head), stmt[1] if len(stmt) > 1 else None)
        if why:
            return err("E0101", f"'{head}' is not a keyword", _tok_span(path, head), why)
    # a word where a keyword is expected: `} esle {`, `inline fun f()`, `} elif`
    if tok.type in names:
        if str(tok) in FOREIGN:
            return err("E0101", f"'{tok}' is not a keyword", _tok_span(path, tok),
                       FOREIGN[str(tok)])
        kws = [_describe(t, lark).strip("'") for t in sorted(expected)]
        note = did_you_mean(str(tok), [k for k in kws if k in KEYWORDS])
        if note:
            return err("E0101", f"'{tok}' is not a keyword", _tok_span(path, tok), note)
    # Python's `if x:` / `else:`
    if tok.type == "COLON" and "LBRACE" in expected and head is not None and \
            head.type in ("IF", "ELSE", "INLINE"):
        return err("E0101", "unexpected ':'; a block is written in braces",
                   _tok_span(path, tok), "write '{' here and close the block with '}' "
                   "(a block takes no ':'; indentation means nothing)")
    return None


# the keyword that a statement's second token says it starts with
_FOLLOWED_BY = {"FN": "inline", "STRING": "include", "LIBPATH": "include"}


def _not_a_keyword(word: str, after: Token | None) -> str:
    """What to write instead of ``word`` at the start of a statement (followed by the
    token ``after``), or ''."""
    if word in FOREIGN:
        return FOREIGN[word]
    note = did_you_mean(word, KEYWORDS)
    if note:
        kw = _FOLLOWED_BY.get(after.type) if after is not None else None
        return did_you_mean(word, [kw]) or note if kw else note
    close = difflib.get_close_matches(word, list(FOREIGN), n=1, cutoff=0.75)
    return FOREIGN[close[0]] if close else ""


def _unclosed(lark: Lark, path: str) -> str:
    opened = getattr(lark.options.postlex, "open", [])
    if opened:
        o = opened[-1]
        return f"the '(' at {path}:{o.line}:{o.column} is not closed"
    return ""


_LOCK = threading.Lock()      # one shared parser whose post-lexer holds per-parse state


def _run(lark: Lark, text: str, path: str):
    # the post-lexer needs the path for its own diagnostics
    lark.options.postlex.path = path
    try:
        return lark.parse(text)
    except (UnexpectedInput, RecursionError):
        raise
    except LarkError as e:   # pragma: no cover - defensive
        raise err("E0101", f"syntax error: {e}", Span(path, 1, 1)) from None


def _check_depth(tree: Tree, path: str) -> None:
    stack = [(tree, 1)]
    while stack:
        node, d = stack.pop()
        if d > MAX_TREE_DEPTH:
            m = node.meta
            line = getattr(m, "line", 1) if not m.empty else 1
            col = getattr(m, "column", 1) if not m.empty else 1
            raise err("E0103", f"statement or expression nested too deeply (limit "
                               f"{MAX_TREE_DEPTH} levels)", Span(path, line, col),
                      "split it with 'let' temporaries")
        for c in node.children:
            if isinstance(c, Tree):
                stack.append((c, d + 1))


# ---------------------------------------------------------------- number literals
_INT_RE = re.compile(r"0[xX][0-9a-fA-F](_?[0-9a-fA-F])*|0[bB][01](_?[01])*|"
                     r"0[oO][0-7](_?[0-7])*|[0-9](_?[0-9])*\Z")
_FLOAT_RE = re.compile(r"([0-9_]+)(?:\.([0-9_]+))?(?:[eE]([+-]?[0-9]+))?\Z")


def int_literal(text: str, span: Span) -> int:
    if _INT_RE.fullmatch(text) is None:
        raise err("E0107", f"invalid number literal '{text[:40]}'", span,
                  "integers are decimal, 0x hex, 0b binary or 0o octal; '_' may separate "
                  "digits")
    if len(text) > MAX_LITERAL_CHARS:
        raise err("E0307", f"integer literal of {len(text)} characters does not fit any "
                           f"register", span)
    s = text.replace("_", "")
    if s[:2] in ("0x", "0X"):
        return int(s[2:], 16)
    if s[:2] in ("0b", "0B"):
        return int(s[2:], 2)
    if s[:2] in ("0o", "0O"):
        return int(s[2:], 8)
    return int(s, 10)


def float_literal(text: str, span: Span) -> Fraction:
    m = _FLOAT_RE.fullmatch(text)
    if m is None or "__" in text or text.endswith("_"):
        raise err("E0107", f"invalid number literal '{text[:40]}'", span)
    if len(text) > MAX_LITERAL_CHARS:
        raise err("E0307", f"decimal literal of {len(text)} characters is too long", span)
    ip, fp, ex = m.group(1), m.group(2) or "", m.group(3)
    e = int(ex) if ex else 0
    if abs(e) > MAX_EXPONENT:
        raise err("E0307", f"exponent {e} of '{text}' is out of range (|e| <= "
                           f"{MAX_EXPONENT})", span)
    digits = (ip + fp).replace("_", "") or "0"
    return Fraction(int(digits)) * Fraction(10) ** (e - len(fp.replace("_", "")))


# ---------------------------------------------------------------- tree -> AST
class Converter:
    def __init__(self, path: str):
        self.path = path

    def span(self, node) -> Span:
        if isinstance(node, Token):
            return _tok_span(self.path, node)
        m = node.meta
        if m.empty:
            return Span(self.path, 1, 1)
        return Span(self.path, m.line, m.column, m.end_line, m.end_column)

    def module(self, tree: Tree, text: str) -> A.Module:
        mod = A.Module(self.span(tree), self.path, [], text)
        for c in tree.children:
            if isinstance(c, Tree):
                mod.items.append(self.item(c))
        return mod

    # -- declarations and statements
    def item(self, t: Tree):
        fn = getattr(self, "d_" + t.data, None)
        if fn is None:
            raise err("E0101", f"unsupported construct {t.data}", self.span(t))
        return fn(t)

    def d_neuron_decl(self, t):
        name = t.children[1]
        return A.NeuronDecl(self.span(t), str(name), self.span(name))

    def d_port_decl(self, t):
        kw, name = t.children[0], t.children[1]
        vt = self.vtype(t.children[3]) if len(t.children) > 3 else None
        return A.PortDecl(self.span(t), str(kw), str(name), self.span(name), vt)

    def d_reg_decl(self, t):
        kw, name = t.children[0], t.children[1]
        vt, init = None, None
        rest = t.children[2:]
        i = 0
        while i < len(rest):
            c = rest[i]
            if isinstance(c, Token) and c.type == "COLON":
                vt = self.vtype(rest[i + 1])
                i += 2
            elif isinstance(c, Token) and c.type == "EQ":
                init = self.expr(rest[i + 1])
                i += 2
            else:
                i += 1
        return A.RegDecl(self.span(t), str(kw), str(name), self.span(name), vt, init)

    def vtype(self, t: Tree):
        parts = [c for c in t.children if not (isinstance(c, Token) and c.type == "DOTDOT")]
        if len(parts) == 1:
            e = self.expr(parts[0])
            if isinstance(e, A.Name):
                return A.TypeName(e.span, e.id)
            raise err("E0309", "expected a type (iN, uN) or a range lo..hi", e.span)
        return A.RangeType(self.span(t), self.expr(parts[0]), self.expr(parts[1]))

    def d_const_decl(self, t):
        name = t.children[1]
        return A.ConstDecl(self.span(t), str(name), self.span(name), self.expr(t.children[3]))

    def d_fn_decl(self, t):
        name = t.children[2]
        params = [(str(c), self.span(c)) for c in t.children[3:]
                  if isinstance(c, Token) and c.type == "NAME"]
        body = self.block(t.children[-1])
        return A.FnDecl(self.span(t), str(name), self.span(name), params, body, self.path)

    def d_include_decl(self, t):
        s = t.children[1]
        return A.Include(self.span(t), str(s)[1:-1], self.span(s), s.type == "LIBPATH")

    def d_label(self, t):
        name = t.children[0]
        return A.LabelDef(self.span(name), str(name))

    def d_let_stmt(self, t):
        name = t.children[1]
        return A.Let(self.span(t), str(name), self.span(name), self.expr(t.children[3]))

    def d_assign_stmt(self, t):
        name = t.children[0]
        return A.Assign(self.span(t), str(name), self.span(name), self.expr(t.children[2]))

    def d_if_stmt(self, t):
        arms = []
        orelse = None
        ch = t.children
        i = 0
        while i < len(ch):
            c = ch[i]
            if isinstance(c, Token) and c.type == "IF":
                arms.append((self.expr(ch[i + 1]), self.block(ch[i + 2])))
                i += 3
            elif isinstance(c, Tree) and c.data == "block":
                orelse = self.block(c)
                i += 1
            else:
                i += 1
        return A.If(self.span(t), arms, orelse)

    def d_call_stmt(self, t):
        return A.CallStmt(self.span(t), self.expr(t.children[0]))

    def d_raw_stmt(self, t):
        name = t.children[0]
        ops = [self.expr(c) for c in t.children[1:] if isinstance(c, Tree) or
               (isinstance(c, Token) and c.type != "COMMA")]
        return A.Raw(self.span(t), str(name), self.span(name), ops)

    def d_return_stmt(self, t):
        return A.Return(self.span(t), self.expr(t.children[1]))

    def d_end_stmt(self, t):
        return A.End(self.span(t))

    def block(self, t: Tree) -> A.Block:
        return A.Block(self.span(t), [self.item(c) for c in t.children if isinstance(c, Tree)])

    # -- expressions
    def expr(self, t) -> A.Expr:
        if isinstance(t, Token):
            # a lone terminal where an expression was expected (inlined ?atom rules)
            sp = self.span(t)
            if t.type == "INT":
                return A.Num(sp, int_literal(str(t), sp))
            if t.type == "FLOAT":
                return A.Float(sp, str(t), float_literal(str(t), sp))
            if t.type == "NAME":
                return A.Name(sp, str(t))
            raise err("E0101", f"unexpected {_found(t)}", sp)
        d = t.data
        sp = self.span(t)
        if d == "int":
            return A.Num(sp, int_literal(str(t.children[0]), sp))
        if d == "float":
            return A.Float(sp, str(t.children[0]), float_literal(str(t.children[0]), sp))
        if d == "name":
            return A.Name(sp, str(t.children[0]))
        if d == "paren":
            inner = self.expr(t.children[1])
            inner.span = sp
            return inner
        if d == "binop":
            l, op, r = t.children
            return A.Binary(sp, str(op), self.expr(l), self.expr(r), self.span(op))
        if d == "unop":
            op, e = t.children
            return A.Unary(sp, str(op), self.expr(e), self.span(op))
        if d == "call":
            name = t.children[0]
            args = [self.expr(c) for c in t.children[2:-1]
                    if c is not None and not (isinstance(c, Token) and c.type == "COMMA")]
            return A.Call(sp, str(name), args, self.span(name))
        raise err("E0101", f"unexpected construct {d}", sp)

"""The words and token shapes of ``.uc``, for the editors' highlighters and the language
server, all read from where the compiler keeps them (so they cannot drift):

* the keywords and the lexical terminals (comments, numbers, strings, operators) from
  the lark grammar ``ucc/grammar/uc.lark`` (:func:`ucc.syntax.parser.terminal_patterns`);
  the declaration keywords are those of its ``*_decl`` and ``let_stmt`` rules;
* the instruction mnemonics and their docs from the ISA table (:mod:`ucc.isa.table`);
* the builtin functions from the lowering's tables (:mod:`ucc.lower.consts`);
* the raw register names (``r0``) and type names (``i24``, ``u23``) from the patterns
  the compiler matches them with.
"""
from __future__ import annotations

import re

from ..isa.table import BY_NAME, MNEMONICS
from ..lower.consts import BUILTINS, CONST_BUILTINS, STMT_BUILTINS
from ..lower.decls import TYPE_RE
from ..lower.scope import RAW_REG
from ..syntax.parser import KEYWORDS, rule_symbols, terminal_patterns

PATTERNS: dict[str, str] = terminal_patterns()       # terminal name -> Python regex

_WORD = re.compile(r"[a-z]+")
KEYWORD_TERMINALS: dict[str, str] = {name: p for name, p in PATTERNS.items()
                                     if _WORD.fullmatch(p) and p in KEYWORDS}


def _declaration_keywords() -> tuple[str, ...]:
    rules = rule_symbols()
    used = set().union(*(syms for rule, syms in rules.items()
                         if rule.endswith("_decl") or rule == "let_stmt"))
    return tuple(w for name, w in KEYWORD_TERMINALS.items() if name in used)


DECLARATION_KEYWORDS: tuple[str, ...] = _declaration_keywords()   # neuron, in, state, ...
CONTROL_KEYWORDS: tuple[str, ...] = tuple(w for w in KEYWORD_TERMINALS.values()
                                          if w not in DECLARATION_KEYWORDS)  # if, else, ...
INSTRUCTIONS: tuple[str, ...] = MNEMONICS
BUILTIN_FUNCTIONS: tuple[str, ...] = tuple(sorted({*BUILTINS, *STMT_BUILTINS,
                                                   *CONST_BUILTINS}))


def _unanchored(pattern: re.Pattern) -> str:
    return pattern.pattern.removesuffix(r"\Z").replace("(", "(?:")


REGISTER = _unanchored(RAW_REG)        # r0, r1, ...: a raw register
TYPE_NAME = _unanchored(TYPE_RE)       # i24, u23: a declared value type

# the operators and punctuation: every terminal of the grammar that is neither a word,
# nor a newline, nor one of the shaped tokens below; longest first, as a lexer tries them
_SHAPED = ("NAME", "INT", "FLOAT", "STRING", "LIBPATH", "COMMENT", "BLOCK_COMMENT", "_NL")
PUNCTUATION_TERMINALS = ("LPAR", "RPAR", "LBRACE", "RBRACE", "COMMA", "COLON", "_SEMI")
SYMBOLS: dict[str, str] = {name: p for name, p in sorted(
    ((n, p) for n, p in PATTERNS.items() if n not in KEYWORD_TERMINALS and n not in _SHAPED),
    key=lambda np: -len(re.sub(r"\\(.)", r"\1", np[1])))}
OPERATORS = {n: p for n, p in SYMBOLS.items() if n not in PUNCTUATION_TERMINALS}
PUNCTUATION = {n: p for n, p in SYMBOLS.items() if n in PUNCTUATION_TERMINALS}


def instruction_doc(mnemonic: str) -> str | None:
    """Markdown for an instruction: its syntax, the ISA table's doc, cycles, overflow
    policy and opcode; None for a word that is no instruction."""
    ins = BY_NAME.get(mnemonic)
    if ins is None:
        return None
    cycles = f"{ins.cycles} cycle{'s' * (ins.cycles != 1)}"
    return (f"```uc\n{ins.syntax()}\n```\n{ins.doc}\n\n"
            f"{ins.group} · {cycles} · overflow: {ins.policy} · opcode {ins.opcode:#04x}")


_PARAMS = "abcdefgh"


def builtin_doc(name: str) -> str | None:
    """Markdown for a builtin function: its call and the instruction it lowers to (with
    that instruction's doc); None for a word that is no builtin."""
    if name in BUILTINS:
        mnemonic, arity, _ = BUILTINS[name]
    elif name in STMT_BUILTINS:
        mnemonic, arity = name, STMT_BUILTINS[name]
    elif name in CONST_BUILTINS:
        return (f"```uc\n{name}(value, frac_bits)\n```\ncompile time: value (a decimal "
                f"or an integer) in fixed point, round(value * 2^frac_bits)")
    else:
        return None
    call = f"{name}({', '.join(_PARAMS[:arity])})"
    return f"```uc\n{call}\n```\nbuiltin, lowers to `{mnemonic}`:\n\n" + \
        instruction_doc(mnemonic)

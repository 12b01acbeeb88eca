"""Material for fuzzing the front end and the tools that read source: the seeds (every
ok_ case and every program), the tokens of token soups and a prelude declaring the names
they use."""
from __future__ import annotations

from pathlib import Path

from ucc.isa.table import MNEMONICS

ROOT = Path(__file__).resolve().parents[2]
SEEDS = [p.read_text(encoding="utf-8", errors="replace")
         for p in sorted((ROOT / "tests" / "cases").glob("ok_*.uc")) +
         sorted((ROOT / "programs").rglob("*.uc"))]

TOKENS = (["neuron", "in", "out", "state", "param", "const", "inline", "fn", "let", "if",
           "else", "return", "include", "end", "x", "y", "r0", "r15", "r99", "p", "o",
           "fx", "send", "trace", "mulshr", "recip12", "clamp", "0", "1", "-1", "0x7f",
           "99999999", "9.8", "1e5", "0b12", "\"lib/fixed.uc\"", "\"nope.uc\"", "i24",
           "include <fixed.uc>\n", "include \"inc/helpers.uc\"\n",
           "include \"inc/has_state.uc\"\n", "include \"a\x00\"", "include \"\"",
           "twice", "div12", "sin12",
           "u3", "..", ":", "=", "==", "(", ")", "{", "}", ",", ";", "\n", "\n", "\n",
           "+", "-", "*", "/", "%", "<<", ">>", "&", "|", "^", "~", "!", "&&", "||", "<",
           ">", "<=", ">=", "!=", "lbl", "lbl:", "//c", "/*", "*/", " ", "\t", "$", "\x00"]
          + list(MNEMONICS))
PRELUDE = "in p\nout o\nstate x: i24 = 0\nstate y: 0..100 = 1\nparam k: i24 = 2\n"

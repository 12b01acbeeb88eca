"""A small TextMate tokenizer, enough for the .uc grammar: ``match`` rules with
``captures``, ``begin``/``end`` rules, ``patterns`` and ``include`` of ``#name`` and
``$self``; at each point the leftmost match wins, the first listed on a tie (a begin
rule's ``end`` before its patterns), as vscode-textmate does.  Lines are matched one at
a time, each with its ``\\n``.  The regular expressions run in Oniguruma
(``onigurumacffi``, as VS Code's vscode-oniguruma) when it is installed, else in
Python's ``re``."""
from __future__ import annotations

import re

try:
    import onigurumacffi
except ImportError:                                   # pragma: no cover
    onigurumacffi = None

ENGINE = "oniguruma" if onigurumacffi is not None else "re"


def compile_regex(pattern: str):
    """The pattern compiled by the engine in use (both expose ``search(text, pos)``
    returning a match with ``start()``, ``end()`` and ``span(group)``)."""
    return onigurumacffi.compile(pattern) if onigurumacffi is not None else \
        re.compile(pattern)


def regexes(grammar: dict) -> list[str]:
    """Every regular expression of the grammar."""
    found: list[str] = []

    def visit(rule):
        if isinstance(rule, dict):
            found.extend(rule[k] for k in ("match", "begin", "end") if k in rule)
            for v in rule.values():
                visit(v)
        elif isinstance(rule, list):
            for v in rule:
                visit(v)
    visit(grammar)
    return found


class Tokenizer:
    def __init__(self, grammar: dict):
        self.grammar = grammar
        self.compiled: dict[str, object] = {}

    def regex(self, pattern: str):
        if pattern not in self.compiled:
            self.compiled[pattern] = compile_regex(pattern)
        return self.compiled[pattern]

    def rules(self, patterns: list[dict]) -> list[dict]:
        """``patterns`` with every include replaced by the rules it names."""
        out: list[dict] = []
        for rule in patterns:
            inc = rule.get("include")
            if inc == "$self":
                out.extend(self.rules(self.grammar["patterns"]))
            elif inc is not None:
                out.extend(self.rules([self.grammar["repository"][inc.lstrip("#")]]))
            elif "match" in rule or "begin" in rule:
                out.append(rule)
            else:
                out.extend(self.rules(rule.get("patterns", [])))
        return out

    def scopes(self, text: str) -> list[tuple[str, ...]]:
        """The scopes of each character of ``text`` (outermost first)."""
        root = (self.grammar["scopeName"],)
        out: list[tuple[str, ...]] = []
        stack: list[tuple[dict, tuple[str, ...]]] = []      # open begin rules
        for line in text.split("\n"):
            line += "\n"
            here = [root] * len(line)
            pos = 0
            while pos < len(line):
                current = stack[-1][1] if stack else root
                patterns = self.rules(stack[-1][0].get("patterns", [])) if stack else \
                    self.rules(self.grammar["patterns"])
                best, best_rule = None, None
                candidates = ([("end", stack[-1][0])] if stack else []) + \
                    [("rule", r) for r in patterns]
                for kind, rule in candidates:
                    pattern = rule["end"] if kind == "end" else \
                        rule.get("match", rule.get("begin"))
                    m = self.regex(pattern).search(line, pos)
                    if m is not None and (best is None or m.start() < best.start()):
                        best, best_rule = m, (kind, rule)
                if best is None:
                    here[pos:] = [current] * (len(line) - pos)
                    break
                here[pos:best.start()] = [current] * (best.start() - pos)
                kind, rule = best_rule
                name = (rule["name"],) if "name" in rule else ()
                if kind == "end":
                    here[best.start():best.end()] = [current] * (best.end() - best.start())
                    stack.pop()
                else:
                    scope = current + name
                    here[best.start():best.end()] = [scope] * (best.end() - best.start())
                    for group, capture in rule.get("captures", {}).items():
                        start, end = best.span(int(group))
                        if start >= 0:
                            here[start:end] = [scope + (capture["name"],)] * (end - start)
                    if "begin" in rule:
                        stack.append((rule, scope))
                pos = max(best.end(), pos + (best.end() == pos))
            out.extend(here)
        return out[:len(text)]

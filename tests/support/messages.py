"""What every diagnostic ucc prints must satisfy, checked on any output: no suggestion
or list of names in a message repeats a name (issue 19).

``repeated_names(output)`` looks at the diagnostics' own lines (``error[...]`` and
``warning[...]`` headers, ``= note:`` lines), not at the source lines they quote, and
returns each list that names something twice: the "did you mean 'a' or 'b'?" of a
misspelt name and the lists that follow ``allowed keys:``, ``one of``, ``known:`` and
the other phrases of :data:`LIST_INTROS`.
"""
from __future__ import annotations

import re

# the phrases after which ucc's messages list names (ucc/, vm/: "', '.join(")
LIST_INTROS = ("allowed keys:", "missing keys:", "templates:", "input ports:",
               "output ports:", "ports:", "types:", "connections:", "it has:", "known:",
               "built in:", "choose from", "expected one of", "one of", "the templates:",
               "looked for", "name a register or port of it:", "name a variable of it:")
_DIAGNOSTIC = re.compile(r"(?:^|\s)(?:error|warning)\[[EW]\d{4}\]|^\s*= (?:note|help):")
_DID_YOU_MEAN = re.compile(r"did you mean (.+?)\?")
_LIST = re.compile(r"(?:" + "|".join(re.escape(p) for p in
                                     sorted(LIST_INTROS, key=len, reverse=True))
                   + r")\s*(.+?)(?=\)|;|\s\(|\.\s|\.$|$)")
_SEPARATOR = re.compile(r",\s*|\s+or\s+")


def diagnostic_lines(output: str) -> list[str]:
    """The lines of ``output`` that are a diagnostic's header or one of its notes."""
    return [line for line in output.splitlines() if _DIAGNOSTIC.search(line)]


def listed_names(line: str) -> list[list[str]]:
    """Each list of names in one diagnostic line."""
    lists = [re.findall(r"'([^']*)'", m.group(1)) for m in _DID_YOU_MEAN.finditer(line)]
    for m in _LIST.finditer(line):
        names = [n.strip().strip("'\"`") for n in _SEPARATOR.split(m.group(1))]
        lists.append([n for n in names if n])
    return [names for names in lists if len(names) > 1]


def repeated_names(output: str) -> list[tuple[str, list[str]]]:
    """(line, list) for every list in a diagnostic of ``output`` that repeats a name."""
    return [(line, names) for line in diagnostic_lines(output)
            for names in listed_names(line) if len(set(names)) < len(names)]

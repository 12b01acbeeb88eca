"""``ucc explain CODE``: a diagnostic code's entry of docs/diagnostics.md.

The codes are those of the registry :mod:`ucc.codes`; their documentation is
``docs/diagnostics.md`` (a row of a code table and/or a ``### CODE`` section), shipped
in the installed package too (ucc.builtin).
"""
from __future__ import annotations

import re

import click

from . import CONTEXT, diag_format_option, fail, guarded

DOC = "diagnostics.md"


def explain_text(code: str, doc: str) -> str | None:
    """The documentation of one diagnostic code from docs/diagnostics.md: its row of a
    code table and/or its ``### CODE`` section."""
    lines = doc.splitlines()
    parts = []
    for line in lines:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 2 and cells[0] == code:
            parts.append(f"{code}: " + " — ".join(c.replace("`", "") for c in cells[1:]))
            break
    for i, line in enumerate(lines):
        if re.match(rf"### {code}\b", line):
            end = next((j for j in range(i + 1, len(lines))
                        if lines[j].startswith("## ") or lines[j].startswith("### ")),
                       len(lines))
            parts.append("\n".join(lines[i:end]).strip())
            break
    return "\n\n".join(parts) + "\n" if parts else None


@click.command(context_settings=CONTEXT)
@click.argument("code")
@diag_format_option
@guarded
def explain(code, diag_format):
    """Explain a diagnostic code (E0xxx, E1xxx, W0xxx or W16xx) from docs/diagnostics.md."""
    from ..codes import CODES
    from ..builtin import doc_path
    code = code.upper()
    if code not in CODES:
        from ..diag import did_you_mean
        raise fail("E0915", f"no diagnostic code '{code}'", did_you_mean(code, sorted(CODES)))
    try:
        doc = doc_path(DOC).read_text(encoding="utf-8")
    except OSError as e:           # a broken install: the registry's line, and why
        click.echo(f"note: cannot read {DOC} ({e.strerror or e}); the registry's summary "
                   "follows", err=True)
        doc = ""
    text = explain_text(code, doc) or f"{code}: {CODES[code].summary}\n"
    click.echo(text, nl=False)

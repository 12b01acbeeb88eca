"""``ucc fmt FILE...``: .uc sources in the one layout (ucc.editor.fmt, docs/editors.md)."""
from __future__ import annotations

import difflib
import sys
from pathlib import Path

import click

from ..diag import Diagnostic, DiagnosticError
from . import (CONTEXT, STDIN, UserError, check_stdin_filename, diag_format_option, emit,
               guarded, input_name, read_source, stdin_filename_option, write_output)


def sources(paths) -> list[str]:
    """The files named, a folder standing for the .uc files below it."""
    out: list[str] = []
    for p in paths:
        if p != "-" and Path(p).is_dir():
            out.extend(str(f) for f in sorted(Path(p).rglob("*.uc")))
        else:
            out.append(p)
    return out


def diff(path: str, old: str, new: str) -> str:
    """A unified diff of a file that would change."""
    return "".join(difflib.unified_diff(old.splitlines(keepends=True),
                                        new.splitlines(keepends=True),
                                        f"{path} (as it is)", f"{path} (formatted)"))


@click.command(context_settings=CONTEXT)
@click.argument("files", nargs=-1, required=True, metavar="FILE...",
                type=click.Path(allow_dash=True))
@click.option("--check", is_flag=True,
              help="Change nothing: print a diff of each file that would change and exit "
                   "1 if any would (for CI and pre-commit).")
@stdin_filename_option
@diag_format_option
@guarded
def fmt(files, check, stdin_filename, diag_format):
    """Format .uc sources in place, in ucc's one layout (a FOLDER: its .uc files).

    Only spaces change: every token, comment and line break stays, so a formatted
    program compiles to the same words. '-' reads standard input and writes the result
    to standard output. A file that does not parse is reported and left as it is.
    The style rules are in docs/editors.md.
    """
    from ..editor.fmt import format_source
    check_stdin_filename(files, stdin_filename)
    diags: list[Diagnostic] = []
    changed: list[str] = []
    failed = 0
    paths = sources(files)
    for path in paths:
        try:
            old = read_source(path, stdin_filename, keep_line_ends=True)
            new = format_source(old, input_name(path, stdin_filename))
        except (DiagnosticError, UserError) as e:
            diags.extend(e.diagnostics)
            failed += 1
            continue
        if new != old:
            changed.append(path)
            if check:
                click.echo(diff(path, old, new), nl=False)
        if path == STDIN and not check:
            write_output("-", new)
        elif new != old and not check:
            write_output(path, new)
    emit(diags, diag_format)
    if diag_format == "text" and files != ("-",):
        verb = "would change" if check else "changed"
        click.echo(f"fmt: {len(paths)} file{'s' * (len(paths) != 1)}, {len(changed)} "
                   f"{verb}, {failed} not parsed", err=True)
    if diags or (check and changed):
        sys.exit(1)

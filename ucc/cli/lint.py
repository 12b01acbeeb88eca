"""``ucc lint FILE...``: the linter's warnings over sources and objects."""
from __future__ import annotations

import sys
from pathlib import Path

import click

from ..diag import Diagnostic, DiagnosticError
from ..profile import Profile
from . import (CONTEXT, UserError, chip_option, diag_format_option, emit, fail, guarded, load_chip,
               read_source)


def lint_path(path: str, profile: Profile) -> list[Diagnostic]:
    """Lint one .uc source (or a .ucx object); problems that stop compilation (or
    loading) come back as errors, so one bad file does not hide the others."""
    from ..lint import lint_object, lint_program
    try:
        if path.endswith(".ucx"):
            from ..backend.objfile import load
            if Path(path).is_dir():
                raise fail("E0910", f"{path}: is a directory, not an object file")
            return lint_object(load(path), profile, path)
        source = read_source(path)
        from ..backend.assemble import assemble
        from ..frontend import lower_file
        prog = lower_file(path, profile, source=source)
        assemble(prog, profile)
        return lint_program(prog, profile)
    except (DiagnosticError, UserError) as e:
        return e.diagnostics


@click.command(context_settings=CONTEXT)
@click.argument("files", nargs=-1, required=True, metavar="FILE...")
@click.option("--werror", is_flag=True, help="Treat warnings as errors (exit 1 on any).")
@chip_option
@diag_format_option
@guarded
def lint(files, werror, chip, diag_format):
    """Report warnings a careful microcode author wants (FILE.uc or FILE.ucx).

    Warning codes (W0xxx) are listed in docs/diagnostics.md. A warning is silenced
    by a comment '// lint: allow W0401' on the line it points at.
    """
    profile = load_chip(chip)
    diags: list[Diagnostic] = []
    for f in files:
        diags.extend(lint_path(f, profile))
    if werror:
        diags = [Diagnostic("error", d.code, d.message, d.span, d.notes) for d in diags]
    emit(diags, diag_format, err=False)
    n_err = sum(d.severity == "error" for d in diags)
    n_warn = len(diags) - n_err
    if diag_format == "text":
        click.echo(f"lint: {len(files)} file{'s' * (len(files) != 1)}, {n_err} "
                   f"error{'s' * (n_err != 1)}, {n_warn} warning{'s' * (n_warn != 1)}",
                   err=True)
    if n_err:
        sys.exit(1)

"""``ucc lint FILE...``: the linter's warnings over sources, objects and network files
(the file's kind decides: a network file gets the network checks of vm.netlint)."""
from __future__ import annotations

import sys
from pathlib import Path

import click

from ..diag import Diagnostic, DiagnosticError
from ..profile import Profile
from . import (CONTEXT, UserError, chip_option, diag_format_option, emit, fail, guarded,
               include_option, load_chip, read_source)


def lint_path(path: str, profile: Profile, include_dirs=()) -> list[Diagnostic]:
    """Lint one .uc source (or a .ucx object); problems that stop compilation (or
    loading) come back as errors, so one bad file does not hide the others."""
    from ..lint import lint_object, lint_source
    from .kinds import expect_kind, file_kind
    try:
        expect_kind(path, "lint", ("source", "object", "network"))
        if path.endswith(".ucx") or file_kind(path) == "object":
            from ..backend.objfile import load
            if Path(path).is_dir():
                raise fail("E0910", f"{path}: is a directory, not an object file")
            return lint_object(load(path), profile, path)
        return lint_source(path, profile, read_source(path), include_dirs)
    except (DiagnosticError, UserError) as e:
        return e.diagnostics


def lint_network_path(path: str, chip: str | None, seen: set[str], include_dirs=()
                      ) -> list[Diagnostic]:
    """Lint a network file: the lint of each program it uses (once per ``ucc lint``
    call: ``seen`` holds the programs linted so far), then the network checks
    (vm.netlint, W16xx).  A file that does not load comes back as its errors."""
    from vm.loader import load_network
    from vm.netlint import lint_network
    try:
        net = load_network(path, load_chip(chip) if chip else None)
    except (DiagnosticError, UserError) as e:
        return e.diagnostics
    out: list[Diagnostic] = []
    for pop in net.populations.values():
        prog = pop.program.path
        if prog not in seen:
            seen.add(prog)
            out.extend(lint_path(prog, net.profile, include_dirs))
    return out + lint_network(net)


@click.command(context_settings=CONTEXT)
@click.argument("files", nargs=-1, required=True, metavar="FILE...")
@click.option("--werror", is_flag=True, help="Treat warnings as errors (exit 1 on any).")
@include_option
@chip_option
@diag_format_option
@guarded
def lint(files, werror, include_dirs, chip, diag_format):
    """Report warnings a careful microcode author wants (FILE.uc, FILE.ucx or NET.yaml).

    Warning codes (W0xxx programs, W16xx networks) are listed in docs/diagnostics.md.
    A network file is linted with each program it uses. A warning is silenced by a
    comment '// lint: allow W0401' ('# lint: allow W1605' in YAML) on the line it
    points at.
    """
    from .kinds import file_kind
    profile = load_chip(chip)
    diags: list[Diagnostic] = []
    seen: set[str] = set()
    for f in files:
        if file_kind(f) == "network":
            diags.extend(lint_network_path(f, chip, seen, include_dirs))
        else:
            diags.extend(lint_path(f, profile, include_dirs))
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

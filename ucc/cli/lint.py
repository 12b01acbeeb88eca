"""``ucc lint FILE...``: the linter's warnings over sources, objects and network files
(the file's kind decides: a network file gets the network checks of vm.netlint)."""
from __future__ import annotations

import sys
from pathlib import Path

import click

from ..diag import Diagnostic, DiagnosticError
from ..profile import Profile
from . import (CONTEXT, STDIN, UserError, check_stdin_filename, chip_option, complete_network,
               diag_format_option, emit, fail, guarded, include_option, input_name, load_chip,
               read_source, stdin_filename_option)
from .network import load_net


def lint_path(path: str, profile: Profile, include_dirs=(), stdin_filename=None
              ) -> list[Diagnostic]:
    """Lint one .uc source (or a .ucx object; ``-``: stdin); problems that stop
    compilation (or loading) come back as errors, so one bad file does not hide the
    others."""
    from ..lint import lint_object, lint_source
    from .kinds import expect_kind, file_kind, text_kind
    name = input_name(path, stdin_filename)
    try:
        expect_kind(path, "lint", ("source", "object", "network"), stdin_filename)
        kind = text_kind(name, read_source(path, stdin_filename)) if path == STDIN \
            else file_kind(path)
        if path.endswith(".ucx") or kind == "object":
            from ..backend.objfile import load, loads
            if Path(path).is_dir():
                raise fail("E0910", f"{path}: is a directory, not an object file")
            obj = loads(read_source(path, stdin_filename), name) if path == STDIN \
                else load(path)
            return lint_object(obj, profile, name)
        return lint_source(name, profile, read_source(path, stdin_filename), include_dirs)
    except (DiagnosticError, UserError) as e:
        return e.diagnostics


def lint_network_path(path: str, chip: str | None, seen: set[str], include_dirs=(),
                      stdin_filename=None) -> list[Diagnostic]:
    """Lint a network file (``-``: stdin): the lint of each program it uses (once per
    ``ucc lint`` call: ``seen`` holds the programs linted so far), then the network
    checks (vm.netlint, W16xx).  A file that does not load comes back as its errors."""
    from vm.netlint import lint_network
    try:
        net = load_net(path, "lint", stdin_filename, load_chip(chip) if chip else None,
                       include_dirs)
    except (DiagnosticError, UserError) as e:
        return e.diagnostics
    out: list[Diagnostic] = []
    for pop in net.populations.values():
        prog = pop.program.path
        if prog not in seen:
            seen.add(prog)
            out.extend(lint_path(prog, net.profile, include_dirs))
    text = read_source(path, stdin_filename) if path == STDIN else None
    return out + lint_network(net, text)


def _kind(path: str, stdin_filename: str | None) -> str | None:
    """The kind of a lint argument: a file's, stdin's, or a built-in's."""
    from .kinds import file_kind, text_kind
    if path == STDIN:
        return text_kind(input_name(path, stdin_filename),
                         read_source(path, stdin_filename))
    return file_kind(path)


@click.command(context_settings=CONTEXT)
@click.argument("files", nargs=-1, required=True, metavar="FILE...",
                type=click.Path(allow_dash=True), shell_complete=complete_network)
@click.option("--werror", is_flag=True, help="Treat warnings as errors (exit 1 on any).")
@include_option
@chip_option
@stdin_filename_option
@diag_format_option
@guarded
def lint(files, werror, include_dirs, chip, stdin_filename, diag_format):
    """Report warnings a careful microcode author wants (FILE.uc, FILE.ucx or NET.yaml).

    Warning codes (W0xxx programs, W16xx networks) are listed in docs/diagnostics.md.
    A network file is linted with each program it uses; a built-in network or program
    is named without its folder ('ucc lint qlearn'); '-' reads stdin. A warning is
    silenced by a comment '// lint: allow W0401' ('# lint: allow W1605' in YAML) on
    the line it points at.
    """
    from ..builtin import resolve
    check_stdin_filename(files, stdin_filename)
    profile = load_chip(chip)
    diags: list[Diagnostic] = []
    seen: set[str] = set()
    for f in files:
        try:
            f = resolve(f, ("network", "source"), "network or program")
            kind = _kind(f, stdin_filename)
        except (DiagnosticError, UserError) as e:
            diags.extend(e.diagnostics)
            continue
        if kind == "network":
            diags.extend(lint_network_path(f, chip, seen, include_dirs, stdin_filename))
        else:
            diags.extend(lint_path(f, profile, include_dirs, stdin_filename))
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

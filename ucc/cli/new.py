"""``ucc new NAME``: a commented starter program."""
from __future__ import annotations

import re
from pathlib import Path

import click

from . import CONTEXT, diag_format_option, fail, guarded, write_output

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@click.command(context_settings=CONTEXT)
@click.argument("name")
@click.option("-o", "--output", metavar="PATH",
              help="File (or folder) to write. Default: NAME.uc")
@click.option("--force", is_flag=True, help="Overwrite an existing file.")
@diag_format_option
@guarded
def new(name, output, force, diag_format):
    """Write a commented starter neuron program NAME.uc that compiles and lints clean."""
    from ..backend.disasm import is_plain_name
    from ..starter import starter_program
    if not _NAME.match(name) or not is_plain_name(name):
        raise fail("E0913", f"'{name}' is not a usable program name",
                   "use letters, digits and '_', not starting with a digit, and not a "
                   "keyword or mnemonic")
    path = output or f"{name}.uc"
    if Path(path).is_dir():
        path = str(Path(path) / f"{name}.uc")
    if Path(path).exists() and not force:
        raise fail("E0914", f"{path}: already exists", "pass --force to overwrite it")
    write_output(path, starter_program(name))
    click.echo(f"wrote {path}; next: ucc compile {path} -f listing", err=True)

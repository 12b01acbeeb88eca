"""``ucc new NAME [--from TEMPLATE]``: a commented starter program, or a copy of one of
the standard library's neuron models (ucc/stdlib/templates/)."""
from __future__ import annotations

import re
from pathlib import Path

import click

from ..library import from_template, template_names
from . import CONTEXT, diag_format_option, fail, guarded, write_output

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@click.command(context_settings=CONTEXT)
@click.argument("name")
@click.option("-o", "--output", metavar="PATH", type=click.Path(),
              help="File (or folder) to write. Default: NAME.uc")
@click.option("--force", is_flag=True, help="Overwrite an existing file.")
@click.option("--from", "template", metavar="TEMPLATE", default=None,
              shell_complete=lambda ctx, param, incomplete: [
                  n for n in template_names() if n.startswith(incomplete)],
              help="Start from a neuron model of the standard library: "
                   + ", ".join(template_names()) + " (docs/stdlib.md).")
@diag_format_option
@guarded
def new(name, output, force, template, diag_format):
    """Write a commented starter neuron program NAME.uc that compiles and lints clean."""
    from ..backend.disasm import is_plain_name
    from ..diag import did_you_mean
    from ..starter import starter_program
    if template is not None and template not in template_names():
        raise fail("E0917", f"'{template}' is not a template of `ucc new --from`",
                   did_you_mean(template, template_names()),
                   "the templates: " + ", ".join(template_names()))
    if not _NAME.match(name) or not is_plain_name(name):
        raise fail("E0913", f"'{name}' is not a usable program name",
                   "use letters, digits and '_', not starting with a digit, and not a "
                   "keyword or mnemonic")
    path = output or f"{name}.uc"
    if Path(path).is_dir():
        path = str(Path(path) / f"{name}.uc")
    if Path(path).exists() and not force:
        raise fail("E0914", f"{path}: already exists", "pass --force to overwrite it")
    write_output(path, starter_program(name) if template is None
                 else from_template(template, name))
    click.echo(f"wrote {path}; next: ucc compile {path} --emit listing", err=True)

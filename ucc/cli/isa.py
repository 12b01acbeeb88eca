"""``ucc isa``: the ISA reference, generated from the ISA table."""
from __future__ import annotations

import click

from . import CONTEXT, chip_option, diag_format_option, fail, guarded, load_chip, write_output


@click.command(context_settings=CONTEXT)
@click.option("--write", is_flag=True, help="Regenerate docs/isa.md in the source tree.")
@click.option("-o", "--output", metavar="PATH", default=None,
              help="Write the reference to PATH instead ('-' = stdout).")
@click.option("--check", is_flag=True, help="Exit 1 if docs/isa.md is stale.")
@chip_option
@diag_format_option
@guarded
def isa(write, output, check, chip, diag_format):
    """Print the ISA reference (Markdown), generated from the ISA table."""
    from ..docgen import ISA_MD, generate
    text = generate(load_chip(chip))
    if check:
        try:
            current = ISA_MD.read_text(encoding="utf-8")
        except OSError:
            current = None
        if current != text:
            raise fail("E0911", f"{ISA_MD}: stale; run 'ucc isa --write'")
        return
    target = str(ISA_MD) if write and output is None else (output or "-")
    write_output(target, text)
    if target != "-":
        click.echo(f"wrote {target}", err=True)

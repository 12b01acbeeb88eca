"""``ucc isa``: the ISA reference, generated from the ISA table."""
from __future__ import annotations

import click

from . import CONTEXT, chip_option, diag_format_option, fail, guarded, load_chip, write_output


@click.command(context_settings=CONTEXT)
@click.option("--write", is_flag=True, help="Regenerate docs/isa.md in the source tree.")
@click.option("-o", "--output", metavar="PATH", default=None, type=click.Path(allow_dash=True),
              help="Write the reference to PATH instead ('-' = stdout).")
@click.option("--check", is_flag=True, help="Exit 1 if docs/isa.md (the checkout's, or the "
              "installed package's copy) is stale.")
@chip_option
@diag_format_option
@guarded
def isa(write, output, check, chip, diag_format):
    """Print the ISA reference (Markdown), generated from the ISA table."""
    from ..builtin import installed
    from ..docgen import generate, isa_md
    text = generate(load_chip(chip))
    if check:
        try:
            current = isa_md().read_text(encoding="utf-8")
        except OSError:
            current = None
        if current != text:
            raise fail("E0911", f"{isa_md()}: stale; run 'ucc isa --write'")
        return
    if write and output is None and installed():
        raise fail("E0911", "--write regenerates docs/isa.md of a source checkout; this "
                            f"ucc is an installed package ({isa_md()})",
                   "write the reference elsewhere with -o PATH")
    target = str(isa_md()) if write and output is None else (output or "-")
    write_output(target, text)
    if target != "-":
        click.echo(f"wrote {target}", err=True)

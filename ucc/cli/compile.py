"""``ucc compile FILE.uc``: a neuron program to microcode words."""
from __future__ import annotations

from pathlib import Path

import click

from . import (CONTEXT, chip_option, diag_format_option, guarded, include_option, load_chip,
               read_source, write_output)


def _default_output(src: str, emit_fmt: str) -> str:
    return str(Path(src).with_suffix(".ucx")) if emit_fmt == "json" else "-"


@click.command(context_settings=CONTEXT)
@click.argument("file", metavar="FILE.uc")
@click.option("-o", "--output", metavar="OUT",
              help="Output file ('-' = stdout). Default: FILE.ucx for json, stdout otherwise.")
@click.option("-f", "--emit", "emit_fmt", type=click.Choice(["json", "listing", "words"]),
              default="json", show_default=True,
              help="json: the .ucx object; listing: address, word, disassembly and source "
                   "line per word; words: one hex word per line.")
@include_option
@chip_option
@diag_format_option
@guarded
def compile(file, output, emit_fmt, include_dirs, chip, diag_format):
    """Compile a neuron program FILE.uc to microcode words."""
    from .kinds import expect_kind
    expect_kind(file, "compile", ("source",))
    source = read_source(file)
    profile = load_chip(chip)
    from ..backend.listing import listing, words_text
    from ..frontend import compile_file
    obj = compile_file(file, profile, source=source, include_dirs=include_dirs)
    if emit_fmt == "json":
        import json
        text = json.dumps(obj.to_dict(), indent=1) + "\n"
    elif emit_fmt == "listing":
        text = listing(obj, profile, file)
    else:
        text = words_text(obj, profile)
    write_output(output or _default_output(file, emit_fmt), text)

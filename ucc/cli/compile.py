"""``ucc compile FILE.uc``: a neuron program to microcode words."""
from __future__ import annotations

from pathlib import Path

import click

from . import (CONTEXT, STDIN, check_stdin_filename, chip_option, diag_format_option, guarded,
               include_option, input_name, load_chip, read_source, stdin_filename_option,
               write_output)

EMITS = ["json", "listing", "words"]


def _default_output(src: str, emit_fmt: str, builtin: bool) -> str:
    """FILE.ucx for the json object: beside the source, or in the working directory for
    a built-in program; stdout otherwise (and for stdin)."""
    if emit_fmt != "json" or src == STDIN:
        return "-"
    out = Path(src).with_suffix(".ucx")
    return out.name if builtin else str(out)


def _emit_choice(emit_fmt: str | None, old: str | None) -> str:
    """--emit, or the deprecated -f (with a note on stderr); the two must agree."""
    if old is not None:
        click.echo(f"note: -f is deprecated (it reads like --format, which sets how "
                   f"diagnostics are printed); use --emit {old}", err=True)
        if emit_fmt is not None and emit_fmt != old:
            raise click.UsageError(f"-f {old} and --emit {emit_fmt} disagree; give --emit")
    return emit_fmt or old or "json"


@click.command(context_settings=CONTEXT)
@click.argument("file", metavar="FILE.uc", type=click.Path(allow_dash=True))
@click.option("-o", "--output", metavar="OUT", type=click.Path(allow_dash=True),
              help="Output file ('-' = stdout). Default: FILE.ucx for json (stdout when "
                   "FILE is '-'; in this folder for a built-in), stdout otherwise.")
@click.option("--emit", "emit_fmt", type=click.Choice(EMITS), default=None,
              help="json (the default): the .ucx object; listing: address, word, "
                   "disassembly and source line per word; words: one hex word per line.")
@click.option("-f", "emit_old", type=click.Choice(EMITS), default=None, hidden=True)
@include_option
@chip_option
@stdin_filename_option
@diag_format_option
@guarded
def compile(file, output, emit_fmt, emit_old, include_dirs, chip, stdin_filename,
            diag_format):
    """Compile a neuron program FILE.uc to microcode words.

    FILE may be '-' (stdin) or a built-in program named without its folder
    ('ucc compile gate.uc': `ucc list` shows them).
    """
    from ..builtin import resolve
    from .kinds import expect_kind
    emit_fmt = _emit_choice(emit_fmt, emit_old)
    check_stdin_filename([file], stdin_filename)
    given, file = file, resolve(file, ("source",), "program")
    expect_kind(file, "compile", ("source",), stdin_filename)
    source = read_source(file, stdin_filename)
    name = input_name(file, stdin_filename)
    profile = load_chip(chip)
    from ..backend.listing import listing, words_text
    from ..frontend import compile_file
    obj = compile_file(name, profile, source=source, include_dirs=include_dirs)
    if emit_fmt == "json":
        import json
        text = json.dumps(obj.to_dict(), indent=1) + "\n"
    elif emit_fmt == "listing":
        text = listing(obj, profile, name)
    else:
        text = words_text(obj, profile)
    write_output(output or _default_output(file, emit_fmt, file != given), text)

"""``ucc disasm OBJ.ucx``: an object back to .uc source."""
from __future__ import annotations

from pathlib import Path

import click

from ..profile import Profile, load_profile
from . import (CONTEXT, STDIN, check_stdin_filename, chip_option_with, diag_format_option, fail,
               guarded, input_name, load_chip, read_source, stdin_filename_option,
               write_output)


def _object_chip(obj, where: str) -> Profile:
    """The profile an object names: a built-in one only (the object file's text is not
    a path to open; a profile file comes through --chip)."""
    from ..profile import builtin_profiles
    known = builtin_profiles()
    if obj.profile not in known:
        raise fail("E0912", f"{where}: the object names chip profile {obj.profile!r}, "
                            f"which is not built in ({', '.join(known)}); pass --chip FILE "
                            "for a profile file")
    return load_profile(obj.profile)


@click.command(context_settings=CONTEXT)
@click.argument("obj_path", metavar="OBJ.ucx", type=click.Path(allow_dash=True))
@click.option("-o", "--output", metavar="OUT.uc", default="-", type=click.Path(allow_dash=True),
              help="Write the source here ('-' = stdout, the default).")
@chip_option_with("Chip profile to decode with. Default: the profile the object names.")
@click.option("-a", "--annotate", is_flag=True,
              help="Add each word's source file:line and text as a comment.")
@stdin_filename_option
@diag_format_option
@guarded
def disasm(obj_path, output, chip, annotate, stdin_filename, diag_format):
    """Disassemble an object ('-': stdin) into .uc source that compiles back to
    identical words."""
    from ..backend.disasm import disassemble
    from ..backend.objfile import load, loads
    from .kinds import expect_kind
    check_stdin_filename([obj_path], stdin_filename)
    if Path(obj_path).is_dir():
        raise fail("E0910", f"{obj_path}: is a directory, not an object file")
    expect_kind(obj_path, "disasm", ("object",), stdin_filename)
    name = input_name(obj_path, stdin_filename)
    obj = loads(read_source(obj_path, stdin_filename), name) if obj_path == STDIN \
        else load(obj_path)
    profile = load_chip(chip) if chip else _object_chip(obj, name)
    write_output(output, disassemble(obj, profile, name, annotate=annotate))

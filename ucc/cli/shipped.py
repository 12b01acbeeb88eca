"""``ucc list [WHAT]``: what ships with ucc — the built-in networks and programs (the
paper's circuit, ucc.builtin), the standard library's includes and templates, and the
chip profiles; ``--path NAME`` prints where a built-in file is."""
from __future__ import annotations

import os
import shutil

import click

from . import CONTEXT, diag_format_option, guarded

WHAT = ("networks", "programs", "library", "templates", "profiles")


def _rows(what: str) -> tuple[str, list[tuple[str, str]]]:
    """(the heading, [(name, description)]) of one section."""
    from .. import builtin, library
    if what in ("networks", "programs"):
        kind = "network" if what == "networks" else "source"
        root = builtin.programs_dir()
        how = "ucc run NAME" if kind == "network" else "ucc compile NAME"
        rows = [(n[:-5] if kind == "network" else n,
                 builtin.describe(os.path.join(root, *n.split("/"))))
                for n in builtin.names(kind)]
        return f"built-in {what} ({how}; in {root}/)", rows
    if what == "library":
        d = library.library_dir()
        return (f"the standard library (include <NAME>; in {d}/)",
                [(n, builtin.describe(os.path.join(d, n))) for n in library.library_names()])
    if what == "templates":
        return ("templates (ucc new CELL --from NAME)",
                [(n, builtin.describe(library.template_path(n)))
                 for n in library.template_names()])
    from ..paths import shown
    from ..profile import PROFILE_DIR, builtin_profiles
    return (f"chip profiles (--chip NAME; in {shown(str(PROFILE_DIR))}/)",
            [(n, "") for n in builtin_profiles()])


@click.command("list", context_settings=CONTEXT)
@click.argument("what", required=False, type=click.Choice(WHAT), metavar="[WHAT]")
@click.option("--path", "path_of", metavar="NAME", default=None,
              help="Print the path of the built-in network or program NAME and exit "
                   "(ucc compile \"$(ucc list --path gate.uc)\").")
@diag_format_option
@guarded
def list_cmd(what, path_of, diag_format):
    """List what ships with ucc: networks, programs, library, templates, profiles
    (WHAT: one of them; default all)."""
    if path_of is not None:
        from ..builtin import resolve
        click.echo(resolve(path_of, ("network", "source"), "network or program",
                           files_first=False))
        return
    width = shutil.get_terminal_size((88, 24)).columns
    for i, section in enumerate([what] if what else WHAT):
        head, rows = _rows(section)
        if i:
            click.echo("")
        click.echo(head + ":")
        name_w = max((len(n) for n, _ in rows), default=0) + 2
        for name, text in rows:
            room = max(width - name_w - 2, 20)
            if len(text) > room:
                text = text[:room - 1].rstrip() + "…"
            click.echo(f"  {name:<{name_w}}{text}".rstrip())

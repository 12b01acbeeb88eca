"""``ucc lsp``: the language server of .uc on standard input and output (ucc.editor.lsp,
docs/editors.md)."""
from __future__ import annotations

import click

from . import CONTEXT, chip_option, fail, guarded, include_option, load_chip

LSP = "pip install 'ucc[lsp]'"


@click.command(context_settings=CONTEXT)
@include_option
@chip_option
@guarded
def lsp(include_dirs, chip):
    """Run the language server for .uc files, talking LSP on stdin and stdout.

    Editors start it themselves (docs/editors.md: VS Code, neovim, others): it reports
    the compiler's errors and the linter's warnings as you type, shows an
    instruction's doc from the ISA table on hover, goes to the definition of labels,
    consts, lets and inline functions, and formats as ucc fmt does. Needs pygls (the
    lsp extra).
    """
    import importlib.util
    for module in ("pygls", "lsprotocol"):
        if importlib.util.find_spec(module) is None:
            raise fail("E0918", f"ucc lsp needs {module}, which is not installed: {LSP}")
    profile = load_chip(chip)
    from importlib.metadata import version

    from ..editor.lsp import server
    server(profile, include_dirs, version("ucc")).start_io()

"""The ``ucc`` command line (click): the group, its shared helpers, and every command.

Each command is a click command in a module of this package, imported only when it is
listed (``ucc --help``) or invoked (see :data:`COMMANDS`): ``ucc run`` does not pay for
the compiler's commands, nor ``ucc compile`` for numpy and the VM.  This module itself
imports nothing of ucc at load time (``python -m ucc.cli`` loads it before
:mod:`ucc.boot` has set up the bytecode cache).

Exit status: 0 success, 1 a user error (diagnostics printed), 2 bad usage (click),
141 (128 + SIGPIPE) when the reader of stdout went away (:func:`stdout_closed`).
No input produces a Python traceback: every command body runs under :func:`guarded`,
which turns :class:`~ucc.diag.DiagnosticError`, :class:`~ucc.profile.ProfileError` and
``OSError`` into diagnostics (set ``UCC_TRACEBACK=1`` to see internal errors raw).
Every code is in the registry :mod:`ucc.codes`.

Adding a command: write a click command in a module here and add
``"name": "ucc.cli.module:attr"`` to :data:`COMMANDS`.  The helpers :func:`guarded`,
:func:`fail`, :func:`load_chip`, :func:`read_source` (and
:func:`ucc.cli.network.load_net`),
:data:`chip_option`, :data:`include_option`, :data:`stdin_filename_option` and
:data:`diag_format_option` are meant for such modules.

Conventions (docs/cli.md): a FILE argument may be ``-`` (stdin; ``--stdin-filename``
names it); ``--format json`` prints diagnostics as one versioned JSON document on
stdout; file arguments are ``click.Path`` (so shells complete their names) and
``--chip`` completes the built-in profiles.
"""
from __future__ import annotations

import functools
import importlib
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterable

# ucc's parallelism is explicit (OpenMP threads in the generated C, worker processes in
# experiments); OpenBLAS's own threads only compete with it for the cores (measured
# 10-17% slower at 10,000 agents on 2 cores).  Set before anything imports numpy.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import click  # noqa: E402

if TYPE_CHECKING:                                     # pragma: no cover
    from ..diag import Diagnostic
    from ..profile import Profile

# name -> "module:attr" of every command; a module is imported when its command is
# listed or invoked
COMMANDS: dict[str, str] = {
    "compile": "ucc.cli.compile:compile",
    "lint": "ucc.cli.lint:lint",
    "fmt": "ucc.cli.fmt:fmt",
    "lsp": "ucc.cli.lsp:lsp",
    "disasm": "ucc.cli.disasm:disasm",
    "new": "ucc.cli.new:new",
    "isa": "ucc.cli.isa:isa",
    "explain": "ucc.cli.explain:explain",
    "run": "ucc.cli.run:run",
    "eval": "ucc.cli.eval:eval_cmd",
    "map": "ucc.cli.map:map_cmd",
    "experiment": "ucc.cli.experiment:experiment_cmd",
    "report": "ucc.cli.experiment:report_cmd",
    "render": "ucc.cli.experiment:render_cmd",
    "list": "ucc.cli.shipped:list_cmd",
    "doctor": "ucc.cli.doctor:doctor",
    "cache": "ucc.cli.cache:cache_cmd",
}

EXIT_INTERRUPTED = 130
MAX_READ_BYTES = 16 << 20      # refuse to slurp huge files (the front end's limit is lower)

# every command's context (also when a command is invoked on its own, as tests do: click
# keeps a command's help option from its first use)
CONTEXT = {"help_option_names": ["-h", "--help"]}


class UserError(Exception):
    """Raised inside a command: carries diagnostics, exit status 1."""

    def __init__(self, diags: Iterable[Diagnostic]):
        self.diagnostics = list(diags)
        super().__init__("; ".join(d.message for d in self.diagnostics))


def fail(code: str, message: str, *notes: str) -> UserError:
    from ..codes import CODES
    from ..diag import Diagnostic
    assert code in CODES, code
    return UserError([Diagnostic("error", code, message, None, [n for n in notes if n])])


def emit(diags: Iterable[Diagnostic], fmt: str = "text", err: bool = True) -> None:
    """Print diagnostics: as text on stderr (stdout when ``err`` is False), or as one
    JSON document (``{"version": 1, "diagnostics": [...]}``, docs/diagnostics.md) on
    stdout.  Nothing for no diagnostics, except the (empty) document of a caller that
    always reports (``ucc lint``: ``err=False``)."""
    diags = list(diags)
    if not diags and (fmt != "json" or err):
        return
    from ..diag import render_all
    click.echo(render_all(diags, fmt), err=err and fmt != "json")


def guarded(fn: Callable) -> Callable:
    """Decorator: run a command, report user errors as diagnostics, exit 1."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from ..diag import Diagnostic, DiagnosticError
        from ..profile import ProfileError
        fmt = kwargs.get("diag_format", "text") or "text"
        try:
            return fn(*args, **kwargs)
        except (click.exceptions.Exit, click.ClickException, click.Abort, SystemExit):
            raise
        except UserError as e:
            emit(e.diagnostics, fmt)
        except DiagnosticError as e:
            emit(e.diagnostics, fmt)
        except ProfileError as e:
            emit([Diagnostic("error", "E0912", str(e))], fmt)
        except BrokenPipeError:
            stdout_closed()
        except OSError as e:
            emit([Diagnostic("error", "E0910", _os_message(e))], fmt)
        except MemoryError as e:         # past the estimate (vm.cost): the machine said no
            detail = f" ({e})" if str(e) else ""
            emit([Diagnostic("error", "E0919", f"out of memory{detail}", None,
                             ["`ucc map NET.yaml --agents N --steps S` shows what a run "
                              "needs; run fewer agents or steps, or probe less"])], fmt)
        except KeyboardInterrupt:        # Ctrl-C: the shell's convention, 128 + SIGINT
            click.echo("ucc: interrupted", err=True)
            sys.exit(EXIT_INTERRUPTED)
        except Exception as e:   # noqa: BLE001 - never a traceback for a user
            if os.environ.get("UCC_TRACEBACK"):
                raise
            emit([Diagnostic("error", "E0999", f"internal error: {type(e).__name__}: {e}",
                             None, ["this is a bug in ucc; set UCC_TRACEBACK=1 for details"])],
                 fmt)
        sys.exit(1)
    return wrapper


EXIT_PIPE = 141     # 128 + SIGPIPE: what a shell reports for a tool stopped by a closed pipe


def stdout_closed() -> None:
    """The reader of stdout went away (``ucc ... | head -1``): stop quietly with status
    EXIT_PIPE, as a Unix tool killed by SIGPIPE.  stdout then goes to /dev/null, so the
    interpreter's flush at exit cannot fail again (Python docs, "Note on SIGPIPE")."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    sys.exit(EXIT_PIPE)


def _os_message(e: OSError) -> str:
    what = e.strerror or str(e)
    return f"{e.filename}: {what}" if e.filename else what


STDIN = "-"                    # a FILE argument naming standard input
STDIN_NAME = "<stdin>"         # its name in diagnostics without --stdin-filename


def input_name(path: str, stdin_filename: str | None = None) -> str:
    """The name diagnostics give the input ``path``: ``--stdin-filename`` (default
    ``<stdin>``) for ``-``, else the path."""
    return (stdin_filename or STDIN_NAME) if path == STDIN else path


def read_stdin() -> bytes:
    """Standard input's bytes, read once per command (a second ``-`` reads the same)."""
    meta = click.get_current_context().meta
    if "ucc.stdin" not in meta:
        stream = getattr(sys.stdin, "buffer", None)
        data = stream.read(MAX_READ_BYTES + 1) if stream is not None else \
            sys.stdin.read(MAX_READ_BYTES + 1).encode("utf-8", "surrogateescape")
        if len(data) > MAX_READ_BYTES:
            raise fail("E0910", f"{STDIN_NAME}: more than {MAX_READ_BYTES} bytes is too "
                                "large for a source file")
        meta["ucc.stdin"] = data
    return meta["ucc.stdin"]


def check_stdin_filename(paths: Iterable[str], stdin_filename: str | None) -> None:
    """``--stdin-filename`` names what ``-`` reads: a usage error without a ``-``."""
    if stdin_filename is not None and STDIN not in paths:
        raise click.UsageError("--stdin-filename names the file read from '-' (stdin); "
                               "give '-' as the FILE")


def read_source(path: str, stdin_filename: str | None = None,
                keep_line_ends: bool = False) -> str:
    """Read a source file (``-``: stdin, named ``stdin_filename``; else only a regular
    file, ucc.files), reporting a missing/unreadable file or directory as E0910.  Line
    ends become ``\n`` unless ``keep_line_ends``.  The text is registered for the
    diagnostics' source lines under :func:`input_name`."""
    from ..diag import SOURCES
    from ..files import FileTooLarge, read_regular
    name = input_name(path, stdin_filename)
    try:
        data = read_stdin() if path == STDIN else read_regular(path, MAX_READ_BYTES)
        text = data.decode("utf-8")
        if not keep_line_ends:                      # as open() in text mode reads it
            text = text.replace("\r\n", "\n").replace("\r", "\n")
    except FileTooLarge:
        raise fail("E0910", f"{path}: larger than {MAX_READ_BYTES:,} bytes: too large for "
                            f"a source file") from None
    except IsADirectoryError:
        raise fail("E0910", f"{path}: is a directory, not a source file") from None
    except FileNotFoundError:
        from ..diag import did_you_mean_file
        raise fail("E0910", f"{path}: no such file", did_you_mean_file(path)) from None
    except UnicodeDecodeError as e:
        raise fail("E0910", f"{name}: not UTF-8 text ({e.reason} at byte {e.start})") from None
    except OSError as e:
        raise fail("E0910", f"{path}: cannot read: {e.strerror or e}") from None
    SOURCES.add(name, text)
    return text


def write_output(path: str, text: str) -> None:
    """Write a result atomically; '-' means stdout.  Errors are E0911."""
    if path == "-":
        click.echo(text, nl=False)
        return
    from ..backend.objfile import write_atomic
    if Path(path).is_dir():
        raise fail("E0911", f"{path}: is a directory; give a file name to -o")
    try:
        write_atomic(path, text)
    except OSError as e:
        raise fail("E0911", f"{path}: cannot write: {e.strerror or e}") from None


def load_chip(chip: str | None) -> Profile:
    from ..profile import load_profile
    return load_profile(chip)


def complete_chip(ctx, param, incomplete: str):
    """Shell completion of ``--chip``: the built-in profiles, and file names."""
    from click.shell_completion import CompletionItem

    from ..profile import builtin_profiles
    return [CompletionItem(n) for n in builtin_profiles() if n.startswith(incomplete)] + \
        [CompletionItem(incomplete, type="file")]


def complete_network(ctx, param, incomplete: str):
    """Shell completion of a network argument: the built-in networks, and file names."""
    from click.shell_completion import CompletionItem

    from ..builtin import names
    return [CompletionItem(n[:-5]) for n in names("network")
            if n.startswith(incomplete)] + [CompletionItem(incomplete, type="file")]


def chip_option_with(help: str):
    """A ``--chip`` option (completing the built-in profiles) with its own help."""
    return click.option("--chip", metavar="FILE_OR_NAME", default=None,
                        shell_complete=complete_chip, help=help)


chip_option = chip_option_with(
    "Chip profile: a built-in name (loihi2) or a TOML file. Default: loihi2.")
stdin_filename_option = click.option(
    "--stdin-filename", metavar="NAME", default=None,
    help="The name of the file read from '-' (stdin), for diagnostics and for relative "
         "paths inside it. Default: <stdin>.")
include_option = click.option(
    "-I", "--include-dir", "include_dirs", multiple=True, metavar="DIR",
    type=click.Path(file_okay=False),
    help="Look for included files in DIR (repeatable), before $UCC_PATH and the "
         "standard library (docs/stdlib.md).")
diag_format_option = click.option(
    "--format", "diag_format", type=click.Choice(["text", "json"]), default="text",
    show_default=True, help="How diagnostics are printed: text on stderr, or one JSON "
                            "document on stdout (docs/diagnostics.md).")


class LazyGroup(click.Group):
    """A group whose commands are imported on demand (see COMMANDS)."""

    def list_commands(self, ctx):
        return sorted(set(super().list_commands(ctx)) | set(COMMANDS))

    def get_command(self, ctx, name):
        cmd = super().get_command(ctx, name)
        if cmd is None and name in COMMANDS:
            mod_name, attr = COMMANDS[name].split(":")
            cmd = getattr(importlib.import_module(mod_name), attr)
        return cmd


@click.group(cls=LazyGroup, context_settings=CONTEXT)
@click.version_option(package_name="ucc", prog_name="ucc")
def main():
    """ucc: an open microcode toolchain for Loihi-like neuromorphic chips.

    Write neuron programs in .uc, compile them to microcode words, lint them,
    disassemble objects, and run networks in the VM.

    Exit status: 0 success, 1 errors (diagnostics are printed), 2 bad usage.
    """
    from .. import status
    status.enable()

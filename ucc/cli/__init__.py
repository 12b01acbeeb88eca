"""The ``ucc`` command line (click).

Exit status: 0 success, 1 a user error (diagnostics printed), 2 bad usage (click).
No input produces a Python traceback: every command body runs under :func:`guarded`,
which turns :class:`~ucc.diag.DiagnosticError`, :class:`~ucc.profile.ProfileError` and
``OSError`` into diagnostics (set ``UCC_TRACEBACK=1`` to see internal errors raw).

Adding a command from another module: write a click command there and either add
``"name": "package.module:attr"`` to :data:`LAZY_COMMANDS`, or declare an entry point
in the ``ucc.commands`` group.  The helpers :func:`guarded`, :func:`load_chip`,
:data:`chip_option` and :data:`diag_format_option` are meant for such modules.
"""
from __future__ import annotations

import functools
import importlib
import os
import re
import sys
from pathlib import Path
from typing import Callable, Iterable

# ucc's parallelism is explicit (OpenMP threads in the generated C, worker processes in
# experiments); OpenBLAS's own threads only compete with it for the cores (measured
# 10-17% slower at 10,000 agents on 2 cores).  Set before anything imports numpy.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

if __name__ == "__main__":           # python -m ucc.cli (the console script: ucc.boot)
    from ucc.boot import bytecode_cache
    bytecode_cache()

import click  # noqa: E402

from .diag import Diagnostic, DiagnosticError, SOURCES, render_all
from .profile import Profile, ProfileError, load_profile

# name -> "module:attr"; imported only when listed or invoked, skipped if the module
# does not exist (yet)
LAZY_COMMANDS: dict[str, str] = {
    "run": "vm.cli:run",
    "eval": "ucc.evalcmd:eval_cmd",
    "map": "ucc.mapping:map_cmd",
    "experiment": "ucc.experiment.cli:experiment_cmd",
    "report": "ucc.experiment.report:report_cmd",
    "render": "ucc.experiment.render:render_cmd",
}

CLI_CODES = {
    "E0910": "cannot read an input file",
    "E0911": "cannot write an output file",
    "E0912": "unusable chip profile",
    "E0913": "bad program name for `ucc new`",
    "E0914": "output file exists",
    "E0915": "unknown diagnostic code for `ucc explain`",
    "E0999": "internal error (a bug in ucc: please report it)",
}


MAX_READ_BYTES = 16 << 20      # refuse to slurp huge files (the front end's limit is lower)


class UserError(Exception):
    """Raised inside a command: carries diagnostics, exit status 1."""

    def __init__(self, diags: Iterable[Diagnostic]):
        self.diagnostics = list(diags)
        super().__init__("; ".join(d.message for d in self.diagnostics))


def fail(code: str, message: str, *notes: str) -> UserError:
    return UserError([Diagnostic("error", code, message, None, [n for n in notes if n])])


def emit(diags: Iterable[Diagnostic], fmt: str = "text", err: bool = True) -> None:
    diags = list(diags)
    if not diags and fmt != "json":
        return
    click.echo(render_all(diags, fmt), err=err)


def guarded(fn: Callable) -> Callable:
    """Decorator: run a command, report user errors as diagnostics, exit 1."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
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
            # the reader went away (`ucc ... | head`): stop quietly, as Unix tools do
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            sys.exit(1)
        except OSError as e:
            emit([Diagnostic("error", "E0910", _os_message(e))], fmt)
        except KeyboardInterrupt:
            raise click.Abort() from None
        except Exception as e:   # noqa: BLE001 - never a traceback for a user
            if os.environ.get("UCC_TRACEBACK"):
                raise
            emit([Diagnostic("error", "E0999", f"internal error: {type(e).__name__}: {e}",
                             None, ["this is a bug in ucc; set UCC_TRACEBACK=1 for details"])],
                 fmt)
        sys.exit(1)
    return wrapper


def _os_message(e: OSError) -> str:
    what = e.strerror or str(e)
    return f"{e.filename}: {what}" if e.filename else what


def read_source(path: str) -> str:
    """Read a source file, reporting a missing/unreadable file or directory as E0910."""
    try:
        size = Path(path).stat().st_size
        if size > MAX_READ_BYTES:
            raise fail("E0910", f"{path}: {size} bytes is too large for a source file")
        text = Path(path).read_text(encoding="utf-8")
    except IsADirectoryError:
        raise fail("E0910", f"{path}: is a directory, not a source file") from None
    except FileNotFoundError:
        raise fail("E0910", f"{path}: no such file") from None
    except UnicodeDecodeError as e:
        raise fail("E0910", f"{path}: not UTF-8 text ({e.reason} at byte {e.start})") from None
    except OSError as e:
        raise fail("E0910", f"{path}: cannot read: {e.strerror or e}") from None
    SOURCES.add(path, text)
    return text


def write_output(path: str, text: str) -> None:
    """Write a result atomically; '-' means stdout.  Errors are E0911."""
    if path == "-":
        click.echo(text, nl=False)
        return
    from .backend.objfile import write_atomic
    if Path(path).is_dir():
        raise fail("E0911", f"{path}: is a directory; give a file name to -o")
    try:
        write_atomic(path, text)
    except OSError as e:
        raise fail("E0911", f"{path}: cannot write: {e.strerror or e}") from None


def load_chip(chip: str | None) -> Profile:
    return load_profile(chip)


def _object_chip(obj, where: str) -> Profile:
    """The profile an object names: a built-in one only (the object file's text is not
    a path to open; a profile file comes through --chip)."""
    from .profile import builtin_profiles
    known = builtin_profiles()
    if obj.profile not in known:
        raise fail("E0912", f"{where}: the object names chip profile {obj.profile!r}, "
                            f"which is not built in ({', '.join(known)}); pass --chip FILE "
                            "for a profile file")
    return load_profile(obj.profile)


chip_option = click.option(
    "--chip", metavar="FILE_OR_NAME", default=None,
    help="Chip profile: a built-in name (loihi2) or a TOML file. Default: loihi2.")
diag_format_option = click.option(
    "--format", "diag_format", type=click.Choice(["text", "json"]), default="text",
    show_default=True, help="How diagnostics are printed.")


class LazyGroup(click.Group):
    """A group whose extra commands are imported on demand (see LAZY_COMMANDS)."""

    def _lazy(self, name: str) -> click.Command | None:
        spec = LAZY_COMMANDS.get(name)
        if spec is None:
            return None
        mod_name, attr = spec.split(":")
        try:
            mod = importlib.import_module(mod_name)
        except ModuleNotFoundError as e:
            if e.name and mod_name.startswith(e.name):
                return None
            raise
        cmd = getattr(mod, attr, None)
        return cmd if isinstance(cmd, click.Command) else None

    def _entry_points(self) -> dict[str, str]:
        try:
            from importlib.metadata import entry_points
            return {ep.name: ep.value for ep in entry_points(group="ucc.commands")}
        except Exception:  # noqa: BLE001
            return {}

    def list_commands(self, ctx):
        names = set(super().list_commands(ctx))
        for n, spec in {**self._entry_points(), **LAZY_COMMANDS}.items():
            LAZY_COMMANDS.setdefault(n, spec)
            if n not in names and self._lazy(n) is not None:
                names.add(n)
        return sorted(names)

    def get_command(self, ctx, name):
        cmd = super().get_command(ctx, name)
        if cmd is None and name in LAZY_COMMANDS:
            cmd = self._lazy(name)         # built in: no need to scan the entry points
        if cmd is None:
            for n, spec in self._entry_points().items():
                LAZY_COMMANDS.setdefault(n, spec)
            cmd = self._lazy(name)
        return cmd


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="ucc", prog_name="ucc")
def main():
    """ucc: an open microcode toolchain for Loihi-like neuromorphic chips.

    Write neuron programs in .uc, compile them to microcode words, lint them,
    disassemble objects, and run networks in the VM.

    Exit status: 0 success, 1 errors (diagnostics are printed), 2 bad usage.
    """


# ------------------------------------------------------------------ compile
def _default_output(src: str, emit_fmt: str) -> str:
    return str(Path(src).with_suffix(".ucx")) if emit_fmt == "json" else "-"


@main.command()
@click.argument("file", metavar="FILE.uc")
@click.option("-o", "--output", metavar="OUT",
              help="Output file ('-' = stdout). Default: FILE.ucx for json, stdout otherwise.")
@click.option("-f", "--emit", "emit_fmt", type=click.Choice(["json", "listing", "words"]),
              default="json", show_default=True,
              help="json: the .ucx object; listing: address, word, disassembly and source "
                   "line per word; words: one hex word per line.")
@chip_option
@diag_format_option
@guarded
def compile(file, output, emit_fmt, chip, diag_format):
    """Compile a neuron program FILE.uc to microcode words."""
    source = read_source(file)
    profile = load_chip(chip)
    from .backend.listing import listing, words_text
    from .frontend import compile_file
    obj = compile_file(file, profile, source=source)
    if emit_fmt == "json":
        import json
        text = json.dumps(obj.to_dict(), indent=1) + "\n"
    elif emit_fmt == "listing":
        text = listing(obj, profile, file)
    else:
        text = words_text(obj, profile)
    write_output(output or _default_output(file, emit_fmt), text)


# ------------------------------------------------------------------ lint
def lint_path(path: str, profile: Profile) -> list[Diagnostic]:
    """Lint one .uc source (or a .ucx object); problems that stop compilation (or
    loading) come back as errors, so one bad file does not hide the others."""
    from .lint import lint_object, lint_program
    try:
        if path.endswith(".ucx"):
            from .backend.objfile import load
            if Path(path).is_dir():
                raise fail("E0910", f"{path}: is a directory, not an object file")
            return lint_object(load(path), profile, path)
        source = read_source(path)
        from .backend.assemble import assemble
        from .frontend import lower_file
        prog = lower_file(path, profile, source=source)
        assemble(prog, profile)
        return lint_program(prog, profile)
    except (DiagnosticError, UserError) as e:
        return e.diagnostics


@main.command()
@click.argument("files", nargs=-1, required=True, metavar="FILE...")
@click.option("--werror", is_flag=True, help="Treat warnings as errors (exit 1 on any).")
@chip_option
@diag_format_option
@guarded
def lint(files, werror, chip, diag_format):
    """Report warnings a careful microcode author wants (FILE.uc or FILE.ucx).

    Warning codes (W0xxx) are listed in docs/diagnostics.md. A warning is silenced
    by a comment '// lint: allow W0401' on the line it points at.
    """
    profile = load_chip(chip)
    diags: list[Diagnostic] = []
    for f in files:
        diags.extend(lint_path(f, profile))
    if werror:
        diags = [Diagnostic("error", d.code, d.message, d.span, d.notes) for d in diags]
    emit(diags, diag_format, err=False)
    n_err = sum(d.severity == "error" for d in diags)
    n_warn = len(diags) - n_err
    if diag_format == "text":
        click.echo(f"lint: {len(files)} file{'s' * (len(files) != 1)}, {n_err} "
                   f"error{'s' * (n_err != 1)}, {n_warn} warning{'s' * (n_warn != 1)}",
                   err=True)
    if n_err:
        sys.exit(1)


# ------------------------------------------------------------------ disasm
@main.command()
@click.argument("obj_path", metavar="OBJ.ucx")
@click.option("-o", "--output", metavar="OUT.uc", default="-",
              help="Write the source here ('-' = stdout, the default).")
@click.option("--chip", metavar="FILE_OR_NAME", default=None,
              help="Chip profile to decode with. Default: the profile the object names.")
@click.option("-a", "--annotate", is_flag=True,
              help="Add each word's source file:line and text as a comment.")
@diag_format_option
@guarded
def disasm(obj_path, output, chip, annotate, diag_format):
    """Disassemble an object into .uc source that compiles back to identical words."""
    from .backend.disasm import disassemble
    from .backend.objfile import load
    if Path(obj_path).is_dir():
        raise fail("E0910", f"{obj_path}: is a directory, not an object file")
    obj = load(obj_path)
    profile = load_chip(chip) if chip else _object_chip(obj, obj_path)
    write_output(output, disassemble(obj, profile, obj_path, annotate=annotate))


# ------------------------------------------------------------------ new
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@main.command()
@click.argument("name")
@click.option("-o", "--output", metavar="PATH",
              help="File (or folder) to write. Default: NAME.uc")
@click.option("--force", is_flag=True, help="Overwrite an existing file.")
@diag_format_option
@guarded
def new(name, output, force, diag_format):
    """Write a commented starter neuron program NAME.uc that compiles and lints clean."""
    from .backend.disasm import is_plain_name
    from .starter import starter_program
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


# ------------------------------------------------------------------ isa
@main.command()
@click.option("--write", is_flag=True, help="Regenerate docs/isa.md in the source tree.")
@click.option("-o", "--output", metavar="PATH", default=None,
              help="Write the reference to PATH instead ('-' = stdout).")
@click.option("--check", is_flag=True, help="Exit 1 if docs/isa.md is stale.")
@chip_option
@diag_format_option
@guarded
def isa(write, output, check, chip, diag_format):
    """Print the ISA reference (Markdown), generated from the ISA table."""
    from .docgen import ISA_MD, generate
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


# ------------------------------------------------------------------ explain
def explain_text(code: str, doc: str) -> str | None:
    """The documentation of one diagnostic code from docs/diagnostics.md: its row of a
    code table and/or its ``### CODE`` section."""
    lines = doc.splitlines()
    parts = []
    for line in lines:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 2 and cells[0] == code:
            parts.append(f"{code}: " + " — ".join(c.replace("`", "") for c in cells[1:]))
            break
    for i, line in enumerate(lines):
        if re.match(rf"### {code}\b", line):
            end = next((j for j in range(i + 1, len(lines))
                        if lines[j].startswith("## ") or lines[j].startswith("### ")),
                       len(lines))
            parts.append("\n".join(lines[i:end]).strip())
            break
    return "\n\n".join(parts) + "\n" if parts else None


@main.command()
@click.argument("code")
@diag_format_option
@guarded
def explain(code, diag_format):
    """Explain a diagnostic code (E0xxx, E1xxx or W0xxx) from docs/diagnostics.md and
    docs/network.md (the network-file and run-time codes)."""
    from .docgen import REPO_ROOT
    code = code.upper()
    docs = []
    for name in ("diagnostics.md", "network.md"):
        path = REPO_ROOT / "docs" / name
        try:
            docs.append(path.read_text(encoding="utf-8"))
        except OSError:
            raise fail("E0910", f"{path}: cannot read the diagnostics reference") from None
    doc = "\n".join(docs)
    text = explain_text(code, doc)
    if text is None:
        known = sorted(set(re.findall(r"\b([EW]\d{4})\b", doc)))
        from .diag import did_you_mean
        raise fail("E0915", f"no diagnostic code '{code}'", did_you_mean(code, known))
    click.echo(text, nl=False)


if __name__ == "__main__":  # pragma: no cover
    main()

"""``ucc cache clean``: empty ucc's caches, saying what went and how many bytes.

The caches (docs/engines.md, "Start-up and caches"), all under
:func:`ucc.paths.cache_root` (``$UCC_CACHE``, else ``$XDG_CACHE_HOME/ucc``, else
``~/.cache/ucc``) but the start-up cache, which ``UCC_LOAD_CACHE=DIR`` may put elsewhere:

* the compiled and lanes engines' libraries: ``ucc-<hash>.so`` in the root, and the
  ``tmp*`` folders of builds that were cut short (only those older than
  :data:`STALE_BUILD_SECONDS`: a younger one may be a build under way);
* the start-up cache (:mod:`ucc.cache`): ``<kind>/<hash>.pickle`` and the temporary
  files of writes cut short;
* Python bytecode (:mod:`ucc.boot`): ``pyc/``.

Only files of these shapes are removed, so a cache root shared with other files (a
``UCC_CACHE`` pointing at a busy folder) keeps them.  Everything removed is rebuilt on
demand.
"""
from __future__ import annotations

import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import click

from . import CONTEXT, diag_format_option, guarded

STALE_BUILD_SECONDS = 600
_LIB = re.compile(r"ucc-[0-9a-f]{32}\.so\Z")
_ENTRY = re.compile(r"([0-9a-f]{64}\.pickle|\.[0-9a-f]{64}\.pickle\..+)\Z")


@dataclass
class Part:
    """One cache: what it is, its folder, and the files of it found there."""
    label: str
    folder: Path
    files: list[Path] = field(default_factory=list)

    @property
    def size(self) -> int:
        total = 0
        for f in self.files:
            try:
                total += f.lstat().st_size
            except OSError:
                pass
        return total


def _walk(folder: Path, keep) -> list[Path]:
    """Every file below ``folder`` for which ``keep(path)`` holds (none if it is absent)."""
    out = []
    for dirpath, dirs, names in os.walk(folder):
        dirs.sort()
        out.extend(p for p in (Path(dirpath) / n for n in sorted(names)) if keep(p))
    return out


def parts() -> list[Part]:
    """ucc's caches as they are on disk now."""
    from .. import cache as load_cache
    from ..paths import cache_root
    root = Path(cache_root())
    libs = Part("compiled engine libraries", root)
    try:
        entries = sorted(root.iterdir()) if root.is_dir() else []
    except OSError:
        entries = []
    now = time.time()
    for p in entries:
        if p.is_file() and _LIB.match(p.name):
            libs.files.append(p)
        elif p.is_dir() and p.name.startswith("tmp") and \
                now - p.stat().st_mtime > STALE_BUILD_SECONDS:
            libs.files.extend(_walk(p, lambda f: True))
    load = Part("start-up cache", load_cache.directory())
    load.files = _walk(load.folder, lambda f: f.parent != load.folder and
                       bool(_ENTRY.match(f.name)))
    pyc = Part("Python bytecode", root / "pyc")
    pyc.files = _walk(pyc.folder, lambda f: f.suffix == ".pyc")
    return [libs, load, pyc]


def human(n: int) -> str:
    """A byte count as 12.3 MB (decimal units)."""
    for unit in ("bytes", "kB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1000
    return f"{n:.1f} GB"                # (not reached)


def _prune(folder: Path, stop: Path) -> None:
    """Remove ``folder`` and its parents up to (not including) ``stop`` while empty."""
    while folder != stop and stop in folder.parents:
        try:
            folder.rmdir()
        except OSError:
            return
        folder = folder.parent


@click.group("cache", context_settings=CONTEXT)
def cache_cmd():
    """ucc's caches: compiled libraries, the start-up cache, bytecode."""


@cache_cmd.command("clean", context_settings=CONTEXT)
@click.option("--dry-run", is_flag=True, help="Say what would be removed; remove nothing.")
@diag_format_option
@guarded
def clean(dry_run, diag_format):
    """Empty ucc's caches (everything in them is rebuilt when next needed) and say
    what was removed and how many bytes."""
    total_files = total_bytes = 0
    failed: list[str] = []
    for part in parts():
        size = part.size
        if not dry_run:
            for f in part.files:
                try:
                    f.unlink()
                except FileNotFoundError:
                    pass
                except OSError as e:
                    failed.append(f"{f}: {e.strerror or e}")
                _prune(f.parent, part.folder)
        verb = "would remove" if dry_run else "removed"
        click.echo(f"{verb} {part.label}: {len(part.files)} file"
                   f"{'s' * (len(part.files) != 1)}, {human(size)} ({part.folder})")
        total_files += len(part.files)
        total_bytes += size
    click.echo(f"{'would remove' if dry_run else 'removed'} {total_files} file"
               f"{'s' * (total_files != 1)}, {human(total_bytes)} in all")
    if failed:
        from . import fail
        raise fail("E0911", f"could not remove {len(failed)} file"
                            f"{'s' * (len(failed) != 1)}", *failed[:5])

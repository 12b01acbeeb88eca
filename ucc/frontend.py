"""The .uc front end: source -> :class:`~ucc.ir.LoweredProgram` -> object.

    lower_file(path, profile, source=None) -> LoweredProgram    (raises DiagnosticError)
    compile_file(path, profile, source=None) -> Object          (lower_file + assemble)
    compile_file_cached(path, profile) -> Object                (through ucc.cache)

``source`` lets callers pass the text instead of reading ``path`` (includes are still
resolved relative to ``path``).  ``include_dirs`` are the ``-I`` folders: an include is
looked for there, then in ``$UCC_PATH``, then in the standard library
(:mod:`ucc.library`).  Every source text is registered with
``ucc.diag.SOURCES`` so diagnostics and listings can show lines.
"""
from __future__ import annotations

import hashlib
import os
import sys

from . import cache
from .backend.assemble import assemble
from .backend.objfile import Object
from .diag import SOURCES, Diagnostic, DiagnosticError
from .ir import LoweredProgram
from .library import search_path
from .profile import Profile

_DEPTH = 20000


def lower_file(path: str, profile: Profile, source: str | None = None,
               reads: list | None = None, include_dirs=(),
               misses: list | None = None) -> LoweredProgram:
    """``reads``, when given, collects (path, text) of every file the compiler read;
    ``misses`` every path an include looked for and did not find."""
    from .lower.program import Lowerer
    old = sys.getrecursionlimit()
    if old < _DEPTH:
        sys.setrecursionlimit(_DEPTH)
    try:
        lw = Lowerer(profile, include_dirs)
        if misses is not None:
            lw.include_misses = misses
        if reads is not None:
            inner = lw.read_source

            def read_source(p, span=None, src=None):
                text = inner(p, span, src)
                reads.append((p, text))
                return text
            lw.read_source = read_source
        return lw.run(str(path), source)
    except DiagnosticError:
        raise
    except RecursionError:
        raise DiagnosticError(Diagnostic("error", "E0103", "program nested too deeply to "
                                         "compile", None)) from None
    except Exception as e:   # a bug in ucc, never the user's fault: no traceback
        raise DiagnosticError(Diagnostic(
            "error", "E0001", f"internal compiler error: {type(e).__name__}: {e}", None,
            ["please report this with the source file"])) from e
    finally:
        if old < _DEPTH:
            sys.setrecursionlimit(old)


def compile_file(path: str, profile: Profile, source: str | None = None,
                 include_dirs=()) -> Object:
    return assemble(lower_file(path, profile, source, include_dirs=include_dirs), profile)


def compile_file_cached(path: str, profile: Profile, include_dirs=()) -> Object:
    """``compile_file(path, profile)``, its result kept in the start-up cache (ucc/cache.py).

    The key is the path, its bytes, the profile and the include search path; the entry
    lists every file read (the main file and its includes: path, real path, SHA-256 of
    the bytes) and every path an include looked for in vain (a file created there
    later would be found first), and is used only while all of them are unchanged.  Their texts go to ``SOURCES`` as a compile
    would put them.  Programs with errors are never stored, so they are compiled (and
    report) as without the cache."""
    path = str(path)
    raw = _read(path) if cache.enabled() else None
    if raw is None:
        return compile_file(path, profile, include_dirs=include_dirs)
    k = cache.key("program", cache.profile_fingerprint(profile), path, raw,
                  "\0".join(search_path(include_dirs)))
    entry = cache.load("program", k)
    if _fresh(entry):
        for p, text in entry["texts"]:
            SOURCES.add(p, text)
        return entry["object"]
    reads: list = []
    misses: list = []
    obj = assemble(lower_file(path, profile, None, reads, include_dirs, misses), profile)
    deps = []
    for p, text in reads:
        data = raw if p == path else _read(p)
        if data is None or _normalize(data) != text:
            return obj                  # changed while compiling: do not store
        deps.append((p, os.path.realpath(p), hashlib.sha256(data).hexdigest()))
    if deps and deps[0][0] == path:
        cache.store("program", k, {"deps": deps, "misses": misses, "texts": reads,
                                   "object": obj})
    return obj


def _read(path: str) -> bytes | None:
    from .files import MAX_SOURCE_BYTES, read_regular
    try:
        return read_regular(path, MAX_SOURCE_BYTES)
    except (OSError, ValueError):
        return None


def _normalize(data: bytes) -> str | None:
    """The text the compiler sees for these bytes (as Lowerer.read_source makes it)."""
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return None
    return text.replace("\r\n", "\n").replace("\r", "\n").lstrip("\ufeff")


def _fresh(entry) -> bool:
    """Whether a cache entry is well formed and every file it read is unchanged."""
    try:
        if not isinstance(entry, dict) or not isinstance(entry["object"], Object):
            return False
        for p, real, digest in entry["deps"]:
            data = _read(p)
            if data is None or hashlib.sha256(data).hexdigest() != digest or \
                    os.path.realpath(p) != real:
                return False
        if any(os.path.exists(p) for p in entry["misses"]):
            return False
        return all(isinstance(p, str) and isinstance(t, str) for p, t in entry["texts"])
    except (KeyError, TypeError, ValueError, OSError):
        return False

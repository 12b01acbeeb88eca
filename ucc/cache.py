"""The start-up cache: results of loading work, content-addressed on disk.

``ucc run NET.yaml`` compiles every ``.uc`` program of the network, composes the YAML
and parses the learning rules before the first step.  Their *successful* results are
stored here, under ``$UCC_CACHE/load`` (default ``~/.cache/ucc/load``, beside the
compiled engine's libraries), so a second start-up reads them back instead:

* the key is the SHA-256 of the kind of entry, the Python version, ucc's own code (every
  ``.py``, ``.lark`` and ``.toml`` file of the ``ucc`` and ``vm`` packages, hashed once
  per process: ~2 ms) and the caller's inputs (source bytes, every field of the chip
  profile, the PyYAML version, ...);
* an entry is ``MAGIC``, the SHA-256 of the payload, a newline and the payload (a
  pickle), written atomically (``ucc.atomic.write_atomic``); an entry that is missing,
  truncated, corrupted or unreadable is ignored (the work is redone and the entry
  rewritten), never an error;
* failures are never stored: a program or rule with errors is compiled again on every
  run and reports its diagnostics exactly as without the cache;
* ``UCC_LOAD_CACHE=off`` (or ``0``, ``no``, ``false``) turns it off; nothing is read or
  written then.  ``UCC_LOAD_CACHE=DIR`` keeps the entries in DIR instead.  Deleting the
  directory is always safe.

Callers: ``ucc.frontend.compile_file_cached`` (``.uc`` objects, checked against every
included file), ``vm.yamlnode.compose`` (YAML node trees), ``vm.loader`` (rules) and
``vm.codegen.lanes.generate_cached`` (the lanes engine's C++ and layout).
"""
from __future__ import annotations

import dataclasses
import hashlib
import importlib.util
import os
import pickle
import sys
from pathlib import Path
from typing import Any

from .paths import OFF as _OFF, cache_root

ENV = "UCC_LOAD_CACHE"
MAGIC = b"ucc-load-cache/1\n"
_ON = ("", "1", "on", "yes", "true")
_CODE: list[str] = []          # the code fingerprint, computed once per process


def enabled() -> bool:
    return os.environ.get(ENV, "").strip().lower() not in _OFF


def directory() -> Path:
    v = os.environ.get(ENV, "").strip()
    if v.lower() not in _ON + _OFF:
        return Path(v)
    return Path(cache_root()) / "load"      # the same root as vm.engines.compiled.cache_dir()


def code_fingerprint() -> str:
    """SHA-256 of the source of the ucc and vm packages (names and contents)."""
    if not _CODE:
        h = hashlib.sha256(sys.version.encode())
        for pkg in ("ucc", "vm"):
            spec = importlib.util.find_spec(pkg)
            for top in (spec.submodule_search_locations or []) if spec else []:
                for dirpath, dirs, files in os.walk(top):
                    dirs[:] = sorted(d for d in dirs if d != "__pycache__")
                    for f in sorted(files):
                        if f.endswith((".py", ".lark", ".toml")):
                            p = os.path.join(dirpath, f)
                            with open(p, "rb") as fh:
                                data = fh.read()
                            rel = os.path.relpath(p, top).encode()
                            h.update(b"%s/%s %d\0" % (pkg.encode(), rel, len(data)) + data)
        _CODE.append(h.hexdigest())
    return _CODE[0]


def profile_fingerprint(profile) -> str:
    """Every field of a chip profile (a frozen dataclass), as text."""
    return repr([(f.name, getattr(profile, f.name)) for f in dataclasses.fields(profile)])


def array_digest(*arrays) -> bytes:
    """The sha256 of numpy arrays' bytes (and shapes and types), read in place: a copy of
    a 16.7M-synapse weight matrix would be 134 MB."""
    import numpy as np
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(memoryview(a).cast("B"))
    return h.digest()


def key(kind: str, *parts: str | bytes) -> str | None:
    """The entry name for ``parts`` (None when the cache is off or ucc's code unreadable)."""
    if not enabled():
        return None
    try:
        code = code_fingerprint()
    except OSError:
        return None
    h = hashlib.sha256(f"{kind}\0{code}\0".encode())
    for p in parts:
        b = p.encode("utf-8", "surrogatepass") if isinstance(p, str) else p
        h.update(b"%d\0" % len(b) + b)
    return h.hexdigest()


def _path(kind: str, k: str) -> Path:
    return directory() / kind / f"{k}.pickle"


def load(kind: str, k: str | None) -> Any:
    """The stored value, or None when absent, corrupted or unreadable."""
    if k is None:
        return None
    try:
        data = _path(kind, k).read_bytes()
        if not data.startswith(MAGIC):
            return None
        digest, _, payload = data[len(MAGIC):].partition(b"\n")
        if digest != hashlib.sha256(payload).hexdigest().encode():
            return None
        return pickle.loads(payload)
    except Exception:  # noqa: BLE001 - a bad entry is a miss, never an error
        return None


def store(kind: str, k: str | None, value: Any) -> None:
    """Store ``value`` (best effort: a read-only or full disk just means no cache)."""
    if k is None:
        return
    from .atomic import write_atomic      # (tempfile: only when storing)
    try:
        payload = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        path = _path(kind, k)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, MAGIC + hashlib.sha256(payload).hexdigest().encode() + b"\n"
                     + payload)
    except Exception:  # noqa: BLE001 - e.g. OSError, or an unpicklable value
        pass

"""The networks, programs and documents shipped with ucc, and how a command finds them.

In a checkout they are the folders ``programs/`` (the paper's circuit: networks, neuron
programs, demos) and ``docs/`` beside the ``ucc`` package; an installed wheel carries
them inside the package, as ``ucc/programs/`` and ``ucc/docs/`` (pyproject.toml maps the
subpackages ``ucc.programs`` and ``ucc.docs`` onto the two folders; only ``*.uc``,
``*.yaml`` and the documents commands read are shipped).  :func:`data_dir` reads the
installed copy through ``importlib.resources`` and, where the package has none (an
editable install or a checkout on ``sys.path``), the checkout's folder beside it.  The
data must be real files (a zipped install is not supported): the compiler opens a
program's includes by path.  docs/packaging.md.

A command argument naming a network (``ucc run``, ``map``, ``lint``, ``experiment
--network``) is resolved by :func:`resolve`: an existing path wins; else a name of a
built-in file (``qlearn``, ``qlearn.yaml``, ``programs/qlearn.yaml``); else E0910 with
the built-in names it may have meant.
"""
from __future__ import annotations

import os
import re
from importlib.resources import files
from pathlib import Path

from .diag import did_you_mean, did_you_mean_file, error
from .paths import shown

PROGRAMS = "programs"
DOCS = "docs"
PREFIX = "programs/"                  # how the docs name a built-in file: programs/qlearn.yaml
KIND_SUFFIX = {"network": ".yaml", "source": ".uc"}


def data_dir(name: str) -> Path:
    """The folder of ucc's data ``name`` (``programs`` or ``docs``): inside the installed
    package, else the checkout's beside the package; E0910 when neither exists (a broken
    install)."""
    inside = Path(str(files("ucc") / name))
    if inside.is_dir():
        return inside
    beside = inside.parent.parent / name
    if beside.is_dir():
        return beside
    raise error("E0910", f"ucc's {name}/ folder is missing (looked in {inside} and "
                         f"{beside}): the installation is incomplete", None,
                "reinstall ucc (pip install ucc, or pip install -e . in a checkout)")


def installed() -> bool:
    """True when the data come from inside the package (an installed wheel), False for a
    checkout's folders."""
    return Path(str(files("ucc") / PROGRAMS)).is_dir()


def programs_dir() -> str:
    """The built-in networks' and programs' folder, as :func:`ucc.paths.shown` writes it
    (``programs`` in a checkout's root)."""
    return shown(str(data_dir(PROGRAMS)))


def doc_path(name: str) -> Path:
    """A shipped document (``diagnostics.md``, ``isa.md``)."""
    return data_dir(DOCS) / name


def names(kind: str = "network") -> list[str]:
    """The built-in files of a kind (``network``: ``qlearn.yaml``, ...; ``source``:
    ``gate.uc``, ``demo/lcg.uc``, ...), relative to :func:`programs_dir`, sorted."""
    root = data_dir(PROGRAMS)
    suffix = KIND_SUFFIX[kind]
    return sorted(p.relative_to(root).as_posix() for p in root.rglob(f"*{suffix}")
                  if p.is_file())


def _candidates(name: str, kinds: tuple[str, ...]) -> list[str]:
    """The built-in names ``name`` may stand for: itself, or with a kind's suffix added."""
    rel = name[len(PREFIX):] if name.startswith(PREFIX) else name
    out = [rel]
    for k in kinds:
        if not rel.endswith(KIND_SUFFIX[k]):
            out.append(rel + KIND_SUFFIX[k])
    return out


def _may_name(name: str) -> bool:
    """Whether ``name`` can name a built-in file: a bare name, ``programs/...`` or a
    path into one of the built-in subfolders (``demo/lcg.uc``)."""
    parts = Path(name).parts
    if os.path.isabs(name) or ".." in parts or not parts:
        return False
    return len(parts) == 1 or parts[0] == PROGRAMS or (data_dir(PROGRAMS) / parts[0]).is_dir()


def find(name: str, kinds: tuple[str, ...] = ("network",)) -> str | None:
    """The path of the built-in file ``name`` names (``qlearn``, ``qlearn.yaml``,
    ``programs/qlearn.yaml``, ``demo/lcg.uc``), or None."""
    if not _may_name(name):
        return None
    known = {n for k in kinds for n in names(k)}
    for cand in _candidates(name.replace(os.sep, "/"), kinds):
        if cand in known:
            return os.path.join(programs_dir(), *cand.split("/"))
    return None


def resolve(path: str, kinds: tuple[str, ...] = ("network",), what: str = "network",
            files_first: bool = True) -> str:
    """The file a command argument names: the path itself when it exists (or is ``-``,
    stdin; not with ``files_first=False``); else the built-in file of that name; else
    E0910 naming what is near: files beside the path, else built-in names."""
    if files_first and (path == "-" or os.path.exists(path)):
        return path
    found = find(path, kinds)
    if found is not None:
        return found
    if not _may_name(path):
        raise error("E0910", f"{path}: no such file", None, did_you_mean_file(path))
    stem = re.sub(r"\.(yaml|yml|uc)$", "", os.path.basename(path))
    builtin = sorted({re.sub(r"\.(yaml|uc)$", "", n) for k in kinds for n in names(k)})
    note = did_you_mean_file(path) or did_you_mean(stem, builtin)
    raise error("E0910", f"{path}: no such file, nor a built-in {what}", None, note,
                "`ucc list` shows the built-in networks and programs")


def describe(path: str | Path) -> str:
    """What a file is, in a line (for ``ucc list``): a network's ``description``, else the
    first sentence of the file's leading comment without the file's own name; ''."""
    try:
        with open(path, encoding="utf-8") as f:
            head = f.read(4000)
    except OSError:
        return ""
    m = re.search(r"^description:[ \t]*(.+?)[ \t]*$", head, re.M)
    if m:
        return m.group(1).strip("\"'")
    text = []
    for line in head.splitlines():
        m = re.match(r"\s*(#|//)\s?(.*)", line)
        if not m or not m.group(2).strip():
            break
        text.append(m.group(2).strip())
    s = " ".join(text)
    s = re.sub(rf"^{re.escape(Path(path).name)}\s*[:—-]\s*", "", s)
    end = re.search(r"[.;](\s+(?=[A-Z(])|$)", s)
    return s[:end.start()] if end else s

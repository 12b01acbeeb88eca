"""The standard library shipped in the package, and the include search path.

``include <name.uc>`` looks for ``name.uc`` in the folders of the search path, in order;
``include "name.uc"`` looks in the including file's folder first, then the same way.
The search path is :func:`search_path`: the ``-I DIR`` options, then the folders of the
environment variable ``UCC_PATH`` (``os.pathsep``-separated), then the library
(``ucc/stdlib/``, package data read through ``importlib.resources``).

The library's templates (``ucc/stdlib/templates/*.uc``) are complete neuron programs
that ``ucc new NAME --from TEMPLATE`` copies; they are not on the search path.
docs/stdlib.md describes every file.
"""
from __future__ import annotations

import os
import re
from importlib.resources import files

from .paths import shown

ENV = "UCC_PATH"
TEMPLATES = "templates"


def library_dir() -> str:
    """The folder of the library's includable files, as :func:`ucc.paths.shown` writes it
    (``ucc/stdlib`` in a checkout's root)."""
    return shown(str(files("ucc") / "stdlib"))


def search_path(include_dirs=()) -> list[str]:
    """The folders an include searches: ``include_dirs``, ``$UCC_PATH``, the library."""
    env = [d for d in os.environ.get(ENV, "").split(os.pathsep) if d]
    out: list[str] = []
    for d in [*map(str, include_dirs), *env, library_dir()]:
        if d not in out:
            out.append(d)
    return out


def find_include(name: str, including_file: str, library: bool,
                 search: list[str]) -> tuple[str | None, list[str]]:
    """(the file an include of ``name`` reads, or None; every path tried, in order).

    ``library`` is True for ``<name>``: only the search path; else the including file's
    folder comes first."""
    folders = ([] if library else [os.path.dirname(including_file)]) + list(search)
    tried: list[str] = []
    for folder in folders:
        path = os.path.normpath(os.path.join(folder, name))
        if path in tried:
            continue
        tried.append(path)
        if os.path.isfile(path):
            return path, tried
    return None, tried


def library_names() -> list[str]:
    """The includable files of the library: ``lcg.uc``, ``fixed.uc``, ..."""
    d = library_dir()
    return sorted(f for f in os.listdir(d) if f.endswith(".uc")) if os.path.isdir(d) else []


def template_names() -> list[str]:
    """The templates of ``ucc new --from``: ``lif``, ``alif``, ..."""
    d = os.path.join(library_dir(), TEMPLATES)
    return sorted(f[:-3] for f in os.listdir(d) if f.endswith(".uc")) \
        if os.path.isdir(d) else []


def template_path(name: str) -> str:
    return os.path.join(library_dir(), TEMPLATES, f"{name}.uc")


_NEURON = re.compile(r"^neuron +[A-Za-z_][A-Za-z0-9_]*", re.M)


def from_template(template: str, name: str) -> str:
    """The text of template ``template`` as the program ``name``: its ``neuron`` line,
    the file name its first comment starts with and the file in its ``ucc ...`` command
    lines renamed."""
    with open(template_path(template), encoding="utf-8") as f:
        text = f.read()
    text = _NEURON.sub(f"neuron {name}", text, count=1)
    file = re.escape(template) + r"\.uc\b"
    text = re.sub(rf"\A// {file}", f"// {name}.uc", text)
    return re.sub(rf"^(//\s+ucc \w+ ){file}", rf"\g<1>{name}.uc", text, flags=re.M)

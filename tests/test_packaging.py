"""The package is self-contained (docs/packaging.md).

* pyproject.toml lists every package of the source tree, and the mapped ones
  (``ucc.programs`` is programs/, ``ucc.docs`` is docs/), and its package-data globs
  take every built-in network and program and the documents commands read;
* the installed layout works from an empty folder: setuptools' ``build_py`` (what a
  wheel holds, without building one: a second or so) into a temporary folder, put on
  ``PYTHONPATH``, runs ``ucc run`` of a built-in network by name, ``ucc explain``,
  ``ucc isa --check`` and ``gymnasium.make("ucc/CartPole-v0")``.

.ci/run does the real thing too: it builds the wheel, installs it into a fresh virtual
environment and runs the same commands from an empty folder.
"""
from __future__ import annotations

import fnmatch
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MAPPED = {"ucc.programs": "programs", "ucc.docs": "docs"}
READ_DOCS = ("diagnostics.md", "isa.md")      # ucc explain, ucc isa --check


def _pyproject() -> dict:
    try:
        import tomllib
    except ImportError:                        # Python 3.10
        import tomli as tomllib
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def _setuptools() -> dict:
    return _pyproject()["tool"]["setuptools"]


def _subpackages(folder: Path, prefix: str, data: bool) -> set[str]:
    """Dotted names of ``folder``'s subfolders holding .py files (or, with ``data``,
    .uc/.yaml files), below ``prefix``."""
    out = set()
    for d in [folder, *sorted(p for p in folder.rglob("*") if p.is_dir())]:
        if d.name == "__pycache__":
            continue
        kinds = ("*.uc", "*.yaml") if data else ("*.py", "*.lark", "*.toml", "*.uc")
        if any(any(d.glob(k)) for k in kinds):
            rel = d.relative_to(folder).parts
            out.add(".".join((prefix, *rel)))
    return out


def test_every_package_is_listed():
    want = _subpackages(ROOT / "ucc", "ucc", False) | _subpackages(ROOT / "vm", "vm", False) \
        | _subpackages(ROOT / "programs", "ucc.programs", True) | {"ucc.docs"}
    have = set(_setuptools()["packages"])
    assert have == want, (f"pyproject.toml [tool.setuptools] packages: add "
                          f"{sorted(want - have)}, remove {sorted(have - want)}")
    assert _setuptools()["package-dir"] == MAPPED


def _shipped(package: str, folder: Path) -> set[str]:
    """The files of ``folder`` (the package ``package``'s) its package-data globs take."""
    data = _setuptools()["package-data"]
    out = set()
    for f in folder.rglob("*"):
        rel = f.relative_to(folder)
        if f.is_file() and len(rel.parts) == 1 and \
                any(fnmatch.fnmatch(f.name, g) for g in data.get(package, [])):
            out.add(f.name)
    return out


def test_every_builtin_file_and_read_document_is_package_data():
    for sub in ["", *sorted(p.name for p in (ROOT / "programs").iterdir() if p.is_dir()
                             and p.name != "__pycache__")]:
        folder = ROOT / "programs" / sub
        package = "ucc.programs" + (f".{sub}" if sub else "")
        files = {f.name for f in folder.iterdir()
                 if f.is_file() and f.suffix in (".uc", ".yaml")}
        assert files <= _shipped(package, folder), (package, files - _shipped(package, folder))
    assert set(READ_DOCS) <= _shipped("ucc.docs", ROOT / "docs")


@pytest.fixture(scope="module")
def installed_layout(tmp_path_factory) -> Path:
    """The packages as a wheel lays them out (setuptools' build_py), in a temp folder."""
    pytest.importorskip("setuptools")
    tmp = tmp_path_factory.mktemp("layout")
    code = ("from setuptools import setup; setup(script_args=['-q', 'egg_info', "
            f"'--egg-base', {str(tmp)!r}, 'build_py', '--build-lib', {str(tmp / 'lib')!r}])")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    assert "Package would be ignored" not in r.stderr, r.stderr
    return tmp / "lib"


def _run(lib: Path, cwd: Path, *argv: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(lib), UCC_PYCACHE="off", COLUMNS="88")
    return subprocess.run([sys.executable, *argv], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=120)


def test_the_installed_layout_works_from_an_empty_folder(installed_layout, tmp_path):
    lib = installed_layout
    assert (lib / "ucc" / "programs" / "qlearn.yaml").is_file()
    assert not (lib / "programs").exists()
    r = _run(lib, tmp_path, "-c", "import ucc, ucc.builtin as b; print(ucc.__file__); "
             "print(b.installed()); print(b.programs_dir())")
    assert r.returncode == 0, r.stderr
    file, installed, programs = r.stdout.split("\n")[:3]
    assert file.startswith(str(lib)) and installed == "True"
    assert programs == str(lib / "ucc" / "programs")
    r = _run(lib, tmp_path, "-m", "ucc", "run", "qlearn", "--updates", "3",
             "--engine", "batched")
    assert r.returncode == 0, r.stderr
    assert f"ran {lib}/ucc/programs/qlearn.yaml" in r.stdout
    r = _run(lib, tmp_path, "-m", "ucc", "explain", "E0402")
    assert r.returncode == 0 and r.stdout.startswith("### E0402 — out of registers"), \
        r.stdout + r.stderr                   # the docs' section, not the registry's line
    r = _run(lib, tmp_path, "-m", "ucc", "isa", "--check")
    assert r.returncode == 0, r.stderr
    r = _run(lib, tmp_path, "-m", "ucc", "isa", "--write")
    assert r.returncode == 1 and "installed package" in r.stderr
    r = _run(lib, tmp_path, "-c", "import gymnasium as g, ucc; "
             "print(g.make('ucc/CartPole-v0').reset(seed=1)[0])")
    assert r.returncode == 0, r.stderr
    assert list(tmp_path.iterdir()) == []       # nothing written into the working folder

"""How includes are found: <name> on the search path (-I, UCC_PATH, the library),
"name" beside the including file first; what a miss says; and the start-up cache
noticing a change of any of it."""
from __future__ import annotations

import os

import pytest

from tests.support.golden import run_cli
from ucc import cache
from ucc.diag import DiagnosticError
from ucc.frontend import compile_file, compile_file_cached, lower_file
from ucc.library import ENV, search_path
from ucc.profile import default_profile

P = default_profile()


@pytest.fixture
def tree(tmp_path, monkeypatch):
    """src/ (the program's folder), inc/ (for -I), env/ (for UCC_PATH), each with a
    fixed.uc of its own."""
    monkeypatch.delenv(ENV, raising=False)
    for d in ("src", "inc", "env"):
        (tmp_path / d).mkdir()
        (tmp_path / d / "fixed.uc").write_text(f"const WHO_{d.upper()} = 1\n")
    return tmp_path


def found(tmp_path, include, include_dirs=()):
    """Which fixed.uc an include of it in src/ reads: 'src', 'inc', 'env' or 'lib'."""
    main = tmp_path / "src" / "main.uc"
    main.write_text(f"include {include}\n")
    reads: list = []
    lower_file(str(main), P, reads=reads, include_dirs=include_dirs)
    path = reads[1][0]
    for d in ("src", "inc", "env"):
        if os.path.dirname(path) == str(tmp_path / d):
            return d
    assert path.endswith(os.path.join("ucc", "stdlib", "fixed.uc")), path
    return "lib"


@pytest.mark.parametrize("include, with_i, with_env, expect", [
    ("<fixed.uc>", False, False, "lib"),
    ("<fixed.uc>", True, False, "inc"),
    ("<fixed.uc>", False, True, "env"),
    ("<fixed.uc>", True, True, "inc"),       # -I before UCC_PATH
    ('"fixed.uc"', True, True, "src"),       # quotes: beside the file first
])
def test_search_order(tree, monkeypatch, include, with_i, with_env, expect):
    if with_env:
        monkeypatch.setenv(ENV, os.pathsep.join([str(tree / "nowhere"), str(tree / "env")]))
    dirs = [str(tree / "inc")] if with_i else []
    assert found(tree, include, dirs) == expect


def test_quoted_include_falls_back_to_the_search_path(tree):
    (tree / "src" / "fixed.uc").unlink()
    assert found(tree, '"fixed.uc"') == "lib"
    assert found(tree, '"fixed.uc"', [str(tree / "inc")]) == "inc"


def test_search_path_order_and_duplicates(tree, monkeypatch):
    monkeypatch.setenv(ENV, os.pathsep.join(["a", "", "b", "a"]))
    path = search_path(["i", "a"])
    assert path[:3] == ["i", "a", "b"] and len(path) == 4
    assert path[-1].endswith(os.path.join("ucc", "stdlib"))


def test_a_miss_lists_every_path_and_the_nearest_names(tree, monkeypatch):
    monkeypatch.setenv(ENV, str(tree / "env"))
    main = tree / "src" / "main.uc"
    main.write_text("include <fixd.uc>\n")
    with pytest.raises(DiagnosticError) as ei:
        lower_file(str(main), P, include_dirs=[str(tree / "inc")])
    d = ei.value.diagnostics[0]
    assert d.code == "E0601" and d.message == "cannot include <fixd.uc>: no such file"
    looked = [str(tree / "inc" / "fixd.uc"), str(tree / "env" / "fixd.uc")]
    assert d.notes[0].startswith("looked for " + ", ".join(looked) + ", ")
    assert d.notes[0].endswith(os.path.join("stdlib", "fixd.uc"))
    assert str(tree / "src") not in d.notes[0]          # <...>: not beside the file
    assert "did you mean 'fixed.uc'" in d.notes[1]


def test_cache_sees_included_files_and_new_files_on_the_path(tree, monkeypatch):
    monkeypatch.setenv(cache.ENV, str(tree / "cache"))
    main = tree / "src" / "main.uc"
    main.write_text("include <lib.uc>\nstate x\nx = K\n")
    (tree / "env" / "lib.uc").write_text("const K = 1\n")
    monkeypatch.setenv(ENV, str(tree / "env"))
    inc = [str(tree / "inc")]

    def k():
        words = compile_file_cached(str(main), P, inc).words
        assert words == compile_file(str(main), P, include_dirs=inc).words
        return words
    first = k()
    assert k() == first                                      # a hit
    (tree / "env" / "lib.uc").write_text("const K = 2\n")    # the included file changed
    second = k()
    assert second != first
    (tree / "inc" / "lib.uc").write_text("const K = 3\n")    # now found first, on -I
    third = k()
    assert third not in (first, second)
    monkeypatch.setenv(ENV, str(tree / "nowhere"))           # the path itself changed
    with pytest.raises(DiagnosticError):
        compile_file_cached(str(main), P, [])


@pytest.mark.parametrize("cmd", ["compile", "lint"])
def test_commands_take_include_dirs(tree, cmd):
    main = tree / "src" / "main.uc"
    main.write_text("include <only_here.uc>\nstate x: 0..9\nx = K\n")
    (tree / "inc" / "only_here.uc").write_text("const K = 3\n")
    extra = ["-f", "words"] if cmd == "compile" else []
    r = run_cli([cmd, str(main), *extra])
    assert r.exit_code == 1 and "E0601" in r.output
    r = run_cli([cmd, "-I", str(tree / "nowhere"), "--include-dir", str(tree / "inc"),
                 str(main), *extra])
    assert r.exit_code == 0, r.output


def test_run_takes_include_dirs(tree):
    main = tree / "src" / "main.uc"
    main.write_text("include <only_here.uc>\nstate x: 0..9\nx = K\n")
    (tree / "inc" / "only_here.uc").write_text("const K = 3\n")
    net = tree / "src" / "net.yaml"
    net.write_text("populations:\n  P:\n    program: main.uc\n    size: 1\nconnections: []\n")
    r = run_cli(["run", str(net), "--steps", "1"])
    assert r.exit_code == 1 and "E0601" in r.output
    r = run_cli(["run", "-I", str(tree / "inc"), str(net), "--steps", "1",
                 "--engine", "reference"])
    assert r.exit_code == 0, r.output

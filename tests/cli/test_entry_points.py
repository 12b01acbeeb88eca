"""The ways to start ucc: ``python -m ucc``, ``ucc.__version__``, and what ``ucc run``
says when the engine it prefers cannot be built ($CC split like a shell; no silent
fallback)."""
from __future__ import annotations

import subprocess
import sys

import pytest

from tests.support.golden import ROOT


def test_python_dash_m_ucc_is_the_command(tmp_path):
    r = subprocess.run([sys.executable, "-m", "ucc", "--version"], cwd=tmp_path,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    import ucc
    assert r.stdout.strip() == f"ucc, version {ucc.__version__}"
    r = subprocess.run([sys.executable, "-m", "ucc", "explain", "E0402"], cwd=tmp_path,
                       capture_output=True, text=True)
    assert r.returncode == 0 and "E0402" in r.stdout


def test_version_is_the_distributions():
    from importlib.metadata import version
    import ucc
    assert ucc.__version__ == version("ucc")
    with pytest.raises(AttributeError):
        ucc.no_such_name


SRC = "int ucc_run(void *p, void *io, void *f) {{ (void)p; (void)io; (void)f; return {}; }}\n"


def _compiles(monkeypatch, tmp_path):
    from tests.support.engines import unavailable
    if unavailable("compiled"):
        pytest.skip(unavailable("compiled"))
    import vm.engines.compiled as C
    monkeypatch.setenv("UCC_CACHE", str(tmp_path))
    monkeypatch.setattr(C, "_LIBS", {})
    return C


def test_cc_is_split_like_a_shell(monkeypatch, tmp_path):
    C = _compiles(monkeypatch, tmp_path)
    monkeypatch.setenv("CC", "env UCC_TEST_VAR=1 cc")          # a wrapper and its arguments
    assert C.compiler() == ["env", "UCC_TEST_VAR=1", "cc"]
    lib, _ = C.build(SRC.format(7))
    assert lib.ucc_run(None, None, None) == 7
    monkeypatch.setenv("CC", "'unbalanced")
    with pytest.raises(C.CompilerUnavailable, match="not a command"):
        C.compiler()


def test_cxx_is_split_like_a_shell(monkeypatch, tmp_path):
    """The lanes engine builds with $CXX (split as $CC is), else with the C compiler."""
    C = _compiles(monkeypatch, tmp_path)
    from vm.engines.lanes import LANE_FLAGS
    monkeypatch.delenv("CXX", raising=False)
    assert C.cxx_compiler() == C.compiler()
    monkeypatch.setenv("CXX", "env UCC_TEST_VAR=2 cc")          # cc compiles -x c++
    assert C.cxx_compiler() == ["env", "UCC_TEST_VAR=2", "cc"]
    lib, _ = C.build('extern "C" ' + SRC.format(9), LANE_FLAGS, C.cxx_compiler())
    assert lib.ucc_run(None, None, None) == 9
    monkeypatch.setenv("CXX", "'unbalanced")
    with pytest.raises(C.CompilerUnavailable, match=r"\$CXX=.*not a command"):
        C.cxx_compiler()
    monkeypatch.setenv("CXX", "no-such-compiler-here -O1")
    with pytest.raises(C.CompilerUnavailable, match="the C\\+\\+ compiler .*no-such-compiler-here "
                                                    "is not found"):
        C.cxx_compiler()


def test_a_broken_cxx_falls_back_to_compiled_and_says_so(monkeypatch, tmp_path):
    _compiles(monkeypatch, tmp_path)             # a temporary cache; skips without cc
    monkeypatch.setenv("CXX", "no-such-compiler-here")
    from tests.support.golden import run_cli
    r = run_cli(["run", "programs/ring_relay.yaml", "--agents", "4", "--steps", "9"])
    assert r.exit_code == 0, r.output
    assert "(compiled engine)" in r.stdout
    assert "note: the lanes engine cannot be built here (the C++ compiler " \
        "$CXX='no-such-compiler-here': no-such-compiler-here is not found or not " \
        "executable)" in r.stderr


def test_a_compiler_without_openmp_is_retried_without_it(monkeypatch, tmp_path):
    C = _compiles(monkeypatch, tmp_path)
    # a wrapper that refuses -fopenmp, as Apple clang does
    cc = tmp_path / "cc-no-omp"
    log = tmp_path / "calls"
    cc.write_text(f'#!/bin/sh\necho "$*" >> {log}\nfor a in "$@"; do [ "$a" = -fopenmp ] && '
                  '{ echo "unsupported option -fopenmp" >&2; exit 1; }; done\nexec cc "$@"\n')
    cc.chmod(0o755)
    monkeypatch.setenv("CC", str(cc))
    lib, _ = C.build(SRC.format(8))
    assert lib.ucc_run(None, None, None) == 8
    calls = log.read_text().splitlines()
    assert len(calls) == 2 and "-fopenmp" in calls[0] and "-fopenmp" not in calls[1]


def test_ucc_run_says_which_engine_it_falls_back_to(monkeypatch, tmp_path):
    _compiles(monkeypatch, tmp_path)
    from tests.support.golden import run_cli
    monkeypatch.setenv("CC", "/nonexistent/cc")
    r = run_cli(["run", str(ROOT / "programs" / "ring_relay.yaml"), "--updates", "2"])
    assert r.exit_code == 0, r.output
    notes = [line for line in r.stderr.splitlines() if line.startswith("note: the ")]
    assert len(notes) == 1, r.stderr                    # once, not per engine tried
    assert "cannot be built here" in notes[0] and "batched engine instead" in notes[0]
    assert "times slower" in notes[0]

"""``ucc doctor`` (compilers, flags, cache folder, engines and their speed) and ``ucc
cache clean`` (what it removes, and what it leaves), always on a temporary cache."""
from __future__ import annotations

import os
import time

import pytest

from tests.support.golden import run_cli

HASH32, HASH64 = "0" * 32, "a" * 64


@pytest.fixture
def cache(monkeypatch, tmp_path):
    """A temporary cache root (never the user's), with the start-up cache inside it."""
    root = tmp_path / "cache"
    monkeypatch.setenv("UCC_CACHE", str(root))
    monkeypatch.delenv("UCC_LOAD_CACHE", raising=False)
    import vm.engines.compiled as C
    monkeypatch.setattr(C, "_LIBS", {})
    return root


def test_cache_root_follows_xdg(monkeypatch, tmp_path):
    from ucc.paths import cache_root
    monkeypatch.delenv("UCC_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache_root() == str(tmp_path / "ucc")
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert cache_root() == os.path.expanduser("~/.cache/ucc")
    monkeypatch.setenv("UCC_CACHE", str(tmp_path / "mine"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache_root() == str(tmp_path / "mine")


def test_doctor(cache):
    from tests.support.engines import available
    t0 = time.perf_counter()
    r = run_cli(["doctor"])
    dt = time.perf_counter() - t0
    assert r.exit_code == 0, r.output
    out = r.stdout
    assert out.startswith("ucc ") and "C compiler:" in out and "C++ compiler:" in out
    assert f"cache:         {cache} ($UCC_CACHE=" in out
    assert "engines on the built-in ring_relay.yaml (18 neurons):" in out
    for name in ("reference", "batched", "compiled", "lanes"):
        line = next(x for x in out.splitlines() if x.startswith(f"  {name} "))
        status = "ok" if available(name) else "unavailable"
        assert line.split()[1] == status, line
        if status == "ok":
            assert "neuron-updates/s" in line
    if available("compiled"):
        assert "built in" in out                   # an empty cache: built, and timed
        assert "ucc run --engine auto, one agent: compiled\n" in out
    assert dt < 5, f"ucc doctor took {dt:.1f} s"
    r = run_cli(["doctor"])                          # now the libraries are cached
    assert "its library from the cache" in r.stdout or not available("compiled")


def test_doctor_says_what_falls_back(cache, monkeypatch):
    monkeypatch.setenv("CC", "no-such-cc")
    monkeypatch.setenv("CXX", "no-such-cxx --flag")
    r = run_cli(["doctor"])
    assert r.exit_code == 0, r.output
    assert "C compiler:    none: the C compiler $CC='no-such-cc': no-such-cc is not found " \
           "or not executable\n" in r.stdout
    assert "  lanes     unavailable" in r.stdout
    assert "ucc run --engine auto, many agents: batched (not lanes: it cannot be built " \
           "here; see above)" in r.stdout


def _touch(path, size=10, age=0.0):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"x" * size)
    if age:
        t = time.time() - age
        os.utime(path, (t, t))
    return path


def test_cache_clean(cache):
    lib = _touch(cache / f"ucc-{HASH32}.so", 1000)
    entry = _touch(cache / "load" / "program" / f"{HASH64}.pickle", 200)
    partial = _touch(cache / "load" / "yaml" / f".{HASH64}.pickle.abc123", 5)
    pyc = _touch(cache / "pyc" / "work" / "ucc" / "x.cpython-311.pyc", 30)
    old_build = _touch(cache / "tmpold" / "net.so", 7)
    os.utime(cache / "tmpold", (time.time() - 3600,) * 2)
    young_build = _touch(cache / "tmpyoung" / "net.c", 3)       # a build under way
    others = [_touch(cache / "notes.txt"), _touch(cache / "load" / "mine.txt"),
              _touch(cache / "ucc-short.so")]
    r = run_cli(["cache", "clean", "--dry-run"])
    assert r.exit_code == 0, r.output
    assert f"would remove compiled engine libraries: 2 files, 1.0 kB ({cache})" in r.stdout
    assert r.stdout.endswith("would remove 5 files, 1.2 kB in all\n")
    assert lib.exists() and entry.exists()
    r = run_cli(["cache", "clean"])
    assert r.exit_code == 0, r.output
    assert r.stdout.splitlines() == [
        f"removed compiled engine libraries: 2 files, 1.0 kB ({cache})",
        f"removed start-up cache: 2 files, 205 bytes ({cache / 'load'})",
        f"removed Python bytecode: 1 file, 30 bytes ({cache / 'pyc'})",
        "removed 5 files, 1.2 kB in all"]
    for gone in (lib, entry, partial, pyc, old_build, cache / "tmpold",
                 cache / "load" / "program", cache / "pyc" / "work"):
        assert not gone.exists(), gone
    for kept in [young_build, cache / "pyc", *others]:
        assert kept.exists(), kept
    r = run_cli(["cache", "clean"])
    assert r.stdout.endswith("removed 0 files, 0 bytes in all\n")


def test_cache_clean_of_a_load_cache_elsewhere(cache, monkeypatch, tmp_path):
    elsewhere = tmp_path / "load-here"
    monkeypatch.setenv("UCC_LOAD_CACHE", str(elsewhere))
    entry = _touch(elsewhere / "rule" / f"{HASH64}.pickle")
    r = run_cli(["cache", "clean"])
    assert f"removed start-up cache: 1 file, 10 bytes ({elsewhere})" in r.stdout
    assert not entry.exists()


def test_a_real_build_is_cleaned(cache):
    from tests.support.engines import available
    if not available("compiled"):
        pytest.skip("no C compiler")
    assert run_cli(["run", "programs/ring_relay.yaml", "--steps", "9"]).exit_code == 0
    assert list(cache.glob("ucc-*.so"))
    r = run_cli(["cache", "clean"])
    assert "removed compiled engine libraries: 1 file," in r.stdout
    assert not list(cache.glob("ucc-*.so"))

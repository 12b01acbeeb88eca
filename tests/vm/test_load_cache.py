"""The start-up cache (ucc/cache.py): programs, YAML node trees and rules of a network.

Hits give the same network as compiling; an edited include, a corrupted entry or a
disabled cache recompile; errors are never stored and are reported exactly as without
the cache."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
from click.testing import CliRunner

import ucc.frontend
from ucc import cache
from ucc.diag import SOURCES, DiagnosticError
from vm import load_network
from ucc.cli.run import run

ROOT = Path(__file__).resolve().parents[2]
PROGRAM = """neuron adder
include "lib/k.uc"
in x
out y
state s: i24 = 0
s = s + K + x
send(y, s)
"""
NET = """populations:
  A: {program: a.uc, size: 2}
connections:
  - {from: A.y, to: A.x, type: one_to_one, weight: 1, learning: {rule: "dw = 2^-1*x0*t"}}
steps: 3
"""


@pytest.fixture
def net(tmp_path, monkeypatch):
    """A network whose program includes lib/k.uc, and an empty cache of its own."""
    monkeypatch.setenv("UCC_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv(cache.ENV, raising=False)
    d = tmp_path / "net"
    (d / "lib").mkdir(parents=True)
    (d / "lib" / "k.uc").write_text("// a constant\nconst K = 3\n")
    (d / "a.uc").write_text(PROGRAM)
    (d / "net.yaml").write_text(NET)
    return d


@pytest.fixture
def compiles(monkeypatch):
    """The number of times the front end lowered a program."""
    calls = []
    real = ucc.frontend.lower_file

    def counting(*a, **k):
        calls.append(a[0])
        return real(*a, **k)
    monkeypatch.setattr(ucc.frontend, "lower_file", counting)
    return calls


def entries(kind: str) -> list[Path]:
    d = cache.directory() / kind
    return sorted(d.glob("*.pickle")) if d.exists() else []


def summary(network) -> tuple:
    progs = {n: (p.program.obj.words, p.program.reg_index, p.program.obj.source_map,
                 p.program.obj.lines, p.program.obj.registers)
             for n, p in network.populations.items()}
    conns = [(c.name, c.weights.tolist(), c.learning) for c in network.connections]
    return progs, conns, network.steps


def run_cli(path: Path, code: int = 0) -> str:
    r = CliRunner().invoke(run, [str(path), "--engine", "reference", "--probe", "A.s"])
    assert r.exit_code == code, r.output
    return re.sub(r" in [0-9.]+ s = [0-9,]+ neuron-updates/s", "", r.output)


def test_a_second_load_is_a_hit_and_gives_the_same_network(net, compiles):
    first = load_network(net / "net.yaml")
    assert len(compiles) == 1
    assert len(entries("program")) == len(entries("yaml")) == len(entries("rule")) == 1
    SOURCES._text.pop(str(net / "lib" / "k.uc"), None)
    second = load_network(net / "net.yaml")
    assert len(compiles) == 1                       # nothing lowered again
    assert summary(first) == summary(second)
    # the compiler's view of the sources is registered as a compile would register it
    assert SOURCES.line(str(net / "lib" / "k.uc"), 2) == "const K = 3"


def test_the_cli_prints_the_same_cold_warm_and_off(net, monkeypatch):
    cold = run_cli(net / "net.yaml")
    warm = run_cli(net / "net.yaml")
    monkeypatch.setenv(cache.ENV, "off")
    off = run_cli(net / "net.yaml")
    assert "probe A.s" in cold and cold == warm == off


def test_the_cli_reports_a_broken_include_the_same_every_time(net, monkeypatch):
    run_cli(net / "net.yaml")
    (net / "lib" / "k.uc").write_text("// a constant\nconst K = 3 +\n")
    outs = [run_cli(net / "net.yaml", 1) for _ in range(2)]
    monkeypatch.setenv(cache.ENV, "off")
    outs.append(run_cli(net / "net.yaml", 1))
    assert "error[E0101]" in outs[0] and "const K = 3 +" in outs[0]
    assert outs[0] == outs[1] == outs[2]


def test_editing_an_included_file_recompiles(net, compiles):
    before = load_network(net / "net.yaml").populations["A"].program.obj.words
    (net / "lib" / "k.uc").write_text("// a constant\nconst K = 5\n")
    after = load_network(net / "net.yaml").populations["A"].program.obj.words
    assert len(compiles) == 2 and before != after
    (net / "lib" / "k.uc").write_text("// a constant\nconst K = 3\n")
    assert load_network(net / "net.yaml").populations["A"].program.obj.words == before
    assert len(compiles) == 3                       # one entry per main file: replaced
    assert len(entries("program")) == 1
    (net / "lib" / "k.uc").unlink()
    with pytest.raises(DiagnosticError) as e:       # a vanished include: compiled, E0601
        load_network(net / "net.yaml")
    assert e.value.diagnostics[0].code == "E0601"


def test_a_corrupted_entry_is_ignored_and_rewritten(net, compiles):
    good = summary(load_network(net / "net.yaml"))
    kinds = ("program", "yaml", "rule")
    saved = {k: entries(k)[0].read_bytes() for k in kinds}
    for damage in (lambda b: b[: len(b) // 2], lambda b: b[:-1] + bytes([b[-1] ^ 1]),
                   lambda b: b"", lambda b: cache.MAGIC + b"0" * 64 + b"\nnot a pickle"):
        for k in kinds:
            entries(k)[0].write_bytes(damage(saved[k]))
        assert summary(load_network(net / "net.yaml")) == good
        for k in kinds:
            assert entries(k)[0].read_bytes() == saved[k]   # recomputed and stored again
    assert len(compiles) == 5
    # a directory in the way of an entry, or an unwritable cache: still no error
    for k in kinds:
        entries(k)[0].unlink()
    (cache.directory() / "program").rmdir()
    (cache.directory() / "program").write_text("not a directory")
    assert summary(load_network(net / "net.yaml")) == good


def test_errors_are_reported_every_time_and_never_stored(net, compiles, monkeypatch):
    load_network(net / "net.yaml")
    stored = entries("program")
    (net / "lib" / "k.uc").write_text("// a constant\nconst K = 3 +\n")
    reports = []
    for _ in range(2):
        with pytest.raises(DiagnosticError) as e:
            load_network(net / "net.yaml")
        reports.append([(d.code, d.message, d.span, d.notes) for d in e.value.diagnostics])
    monkeypatch.setenv(cache.ENV, "off")
    with pytest.raises(DiagnosticError) as e:
        load_network(net / "net.yaml")
    off = [(d.code, d.message, d.span, d.notes) for d in e.value.diagnostics]
    assert reports[0] == reports[1] == off and [d[0] for d in off] == ["E0202", "E0101"]
    assert len(compiles) == 4
    assert entries("program") == stored             # no entry for the broken program


def test_rule_and_yaml_errors_are_not_cached_away(net):
    load_network(net / "net.yaml")                  # the good rule and YAML are stored
    text = NET.replace("2^-1*x0*t", "2^-1*x0*q")
    (net / "net.yaml").write_text(text)
    for _ in range(2):
        with pytest.raises(DiagnosticError) as e:
            load_network(net / "net.yaml")
        assert e.value.diagnostics[0].code == "E1401"
        assert "unknown variable 'q'" in e.value.diagnostics[0].message
    (net / "net.yaml").write_text(NET + "  - {from: A.y\n")
    for _ in range(2):
        with pytest.raises(DiagnosticError) as e:
            load_network(net / "net.yaml")
        assert e.value.diagnostics[0].code == "E1101"


def test_disabled_by_the_environment(net, compiles, monkeypatch):
    for value in ("off", "0", "no", "FALSE"):
        monkeypatch.setenv(cache.ENV, value)
        load_network(net / "net.yaml")
    assert len(compiles) == 4
    assert not (cache.directory()).exists()         # nothing read, nothing written


def test_a_directory_of_its_own(net, compiles, monkeypatch, tmp_path):
    monkeypatch.setenv(cache.ENV, str(tmp_path / "mine"))
    load_network(net / "net.yaml")
    load_network(net / "net.yaml")
    assert len(compiles) == 1 and len(list((tmp_path / "mine" / "program").iterdir())) == 1
    assert not (tmp_path / "cache").exists()


def test_every_network_of_programs_loads_the_same_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("UCC_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv(cache.ENV, raising=False)
    for path in sorted((ROOT / "programs").glob("*.yaml")):
        cold, warm = load_network(path), load_network(path)
        monkeypatch.setenv(cache.ENV, "off")
        off = load_network(path)
        monkeypatch.delenv(cache.ENV)
        assert summary(cold) == summary(warm) == summary(off), path.name

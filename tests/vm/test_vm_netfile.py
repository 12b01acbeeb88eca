"""Bad network files give clean diagnostics (file, key path, line), never a traceback."""
from __future__ import annotations

import random
import shutil
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ucc.diag import DiagnosticError
from vm import load_network, loads_network
from ucc.cli.run import run

ROOT = Path(__file__).resolve().parents[2]
RING = (ROOT / "programs" / "ring_relay.yaml").read_text()


@pytest.fixture()
def netdir(tmp_path):
    for f in ("gate.uc", "relay.uc"):
        shutil.copy(ROOT / "programs" / f, tmp_path / f)
    return tmp_path


def replace(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


BAD = [
    # (name, mutation, code, key path fragment, line of the offending value, message part)
    ("missing program", lambda t: replace(t, "program: gate.uc", "program: nope.uc"),
     "E1111", "populations.G.program", 13, "not found"),
    ("unknown population", lambda t: replace(t, "{from: G.fire, to: R.emit",
                                             "{from: G.fire, to: Q.emit"),
     "E1117", "connections[1].to", 25, "unknown population 'Q'"),
    ("unknown port", lambda t: replace(t, "to: R.emit", "to: R.emti"),
     "E1118", "connections[1].to", 25, "did you mean 'emit'"),
    ("weight 300", lambda t: replace(t, "type: one_to_one, weight: 1}\n  - {from: G.fire, to: R.store",
                                     "type: one_to_one, weight: 300}\n  - {from: G.fire, to: R.store"),
     "E1119", "connections[1].weight", 25, "weight 300"),
    ("size mismatch", lambda t: replace(t, "kick: [1, 0, 0, 0, 0, 0, 0, 0, 0]",
                                        "kick: [1, 0, 0]"),
     "E1115", "populations.G.init.kick", 16, "size mismatch"),
    ("one_to_one size", lambda t: replace(t, "    size: 9\n    init:\n      held",
                                          "    size: 5\n    init:\n      held"),
     "E1115", "connections[1].to", 25, "size mismatch"),
    ("unknown key", lambda t: replace(t, "populations:", "popluations:"),
     "E1105", "popluations", 11, "did you mean 'populations'"),
    ("unknown pop key", lambda t: replace(t, "    size: 9\n    init:\n      kick",
                                          "    sise: 9\n    init:\n      kick"),
     "E1105", "populations.G.sise", 14, "did you mean 'size'"),
    ("unknown register", lambda t: replace(t, "      held:", "      hold:"),
     "E1114", "populations.R.init.hold", 21, "did you mean 'held'"),
    ("bad type", lambda t: replace(t, "type: ring, weight: 1}        #",
                                   "type: rign, weight: 1}        #"),
     "E1105", "connections[0].type", 24, "did you mean 'ring'"),
    ("bad init expression", lambda t: replace(t, '"seed * 100 + i"', '"seed * 100 + j"'),
     "E1116", "populations.R.init.held", 21, "unknown name 'j'"),
    ("malformed yaml", lambda t: replace(t, "populations:\n  G:", "populations:\n  G: [\n"),
     "E1101", "", 15, "malformed YAML"),
    ("bad gating", lambda t: replace(t, "population: G\n  period: 9",
                                     "population: Gx\n  period: 9"),
     "E1117", "gating.population", 30, "unknown population 'Gx'"),
    ("bad probe", lambda t: replace(t, "probes: [R.held, G.fire]", "probes: [R.hold, G.fire]"),
     "E1120", "probes[0]", 33, "did you mean 'held'"),
]


@pytest.mark.parametrize("name, mutate, code, path, line, msg", BAD, ids=[b[0] for b in BAD])
def test_bad_network_files(netdir, name, mutate, code, path, line, msg):
    f = netdir / "net.yaml"
    f.write_text(mutate(RING))
    with pytest.raises(DiagnosticError) as e:
        load_network(f)
    d = e.value.diagnostics[0]
    text = d.message + " ".join(d.notes)
    assert d.code == code, text
    assert path in d.message, text
    assert msg in text
    assert d.span is not None and d.span.file == str(f) and d.span.line == line, d.span
    # and the CLI: exit 1, file:line in the message, no traceback
    r = CliRunner().invoke(run, [str(f)])
    assert r.exit_code == 1, r.output
    assert f"{f}:{line}:" in r.output and "Traceback" not in r.output


@pytest.mark.parametrize("content", [b"\x89PNG\r\n\x1a\n\x00\x00binary", b"just some words",
                                     b"- a\n- list\n", b"", b"{populations: {}}",
                                     "populations: caf\xe9".encode("latin-1")])
def test_not_a_network_at_all(tmp_path, content):
    f = tmp_path / "net.yaml"
    f.write_bytes(content)
    r = CliRunner().invoke(run, [str(f)])
    assert r.exit_code == 1
    assert str(f) in r.output and "Traceback" not in r.output and "internal error" not in r.output


def test_missing_file_and_directory(tmp_path):
    for p in (tmp_path / "nope.yaml", tmp_path):
        r = CliRunner().invoke(run, [str(p)])
        assert r.exit_code == 1 and str(p) in r.output and "Traceback" not in r.output


def test_uc_compile_error_passes_through(netdir):
    (netdir / "gate.uc").write_text("neuron gate\nin prev\nout fire\nsend(fire, 1 +)\nend\n")
    f = netdir / "net.yaml"
    f.write_text(RING)
    r = CliRunner().invoke(run, [str(f)])
    assert r.exit_code == 1 and "gate.uc:4" in r.output and "populations.G.program" in r.output


# ------------------------------------------------------------------ random mutations
def _check_clean(text, file):
    try:
        loads_network(text, file)
    except DiagnosticError as e:
        for d in e.diagnostics:
            assert d.message
            assert (d.span is not None and d.span.line >= 1) or file in d.message
    # anything else propagates and fails the test


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ops=st.lists(st.tuples(st.sampled_from(["del", "ins", "dup", "swap", "cut", "line"]),
                              st.integers(0, 10_000), st.integers(0, 10_000),
                              st.sampled_from(list(":-[]{}#,'\"&*!|> \n\t0a9%@`"))),
                    min_size=1, max_size=4))
def test_random_text_mutations_give_clean_errors(ops):
    text = RING
    for op, a, b, ch in ops:
        n = max(len(text), 1)
        i = a % n
        lines = text.splitlines(keepends=True) or [""]
        if op == "del":
            text = text[:i] + text[i + 1 + b % 5:]
        elif op == "ins":
            text = text[:i] + ch + text[i:]
        elif op == "dup":
            k = a % len(lines)
            lines.insert(k, lines[k])
            text = "".join(lines)
        elif op == "swap":
            j, k = a % len(lines), b % len(lines)
            lines[j], lines[k] = lines[k], lines[j]
            text = "".join(lines)
        elif op == "cut":
            text = text[:i]
        else:
            k = a % len(lines)
            lines[k] = ch * (b % 7) + "\n"
            text = "".join(lines)
    _check_clean(text, str(ROOT / "programs" / "net.yaml"))


JUNK = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 6, 10 ** 6),
                 st.integers(-(1 << 70), 1 << 70), st.floats(allow_nan=False),
                 st.text(max_size=8), st.lists(st.integers(-300, 300), max_size=10),
                 st.dictionaries(st.text(max_size=5), st.integers(), max_size=3))


def _paths(obj, prefix=()):
    yield prefix
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, prefix + (i,))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10 ** 6), junk=JUNK, delete=st.booleans())
def test_random_value_mutations_give_clean_errors(seed, junk, delete):
    data = yaml.safe_load(RING)
    paths = [p for p in _paths(data) if p]
    path = random.Random(seed).choice(paths)
    parent = data
    for k in path[:-1]:
        parent = parent[k]
    if delete:
        del parent[path[-1]]
    else:
        parent[path[-1]] = junk
    _check_clean(yaml.safe_dump(data), str(ROOT / "programs" / "net.yaml"))


def test_a_misspelled_key_gets_one_suggestion(netdir):
    f = netdir / "net.yaml"
    f.write_text(RING.replace("populations:", "populatons:", 1))
    r = CliRunner().invoke(run, [str(f)])
    assert r.exit_code == 1 and "E1105" in r.output
    assert "did you mean 'populations'?" in r.output           # once, not twice


def test_did_you_mean_never_repeats_a_suggestion():
    from ucc.diag import did_you_mean
    assert did_you_mean("stat", ["state", "state", "start", "state"]) == \
        "did you mean 'state' or 'start'?"
    assert did_you_mean("zzz", ["state", "state"]) == ""

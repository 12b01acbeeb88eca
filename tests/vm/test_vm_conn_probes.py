"""Connection probes (weights, tags and traces over time; vm/probes.py), `ucc run --out`
and a closed stdout (docs/vm.md#connection-probes, docs/network.md#probes)."""
from __future__ import annotations

import functools
import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import ucc.cli.run as run_mod
from ucc.cli.run import run
from ucc.diag import DiagnosticError
from vm import Simulation, loads_network
from vm.probes import ProbeError
from vm.sim import LANES_MIN_EVERY, auto_engines

ROOT = Path(__file__).resolve().parents[2]
PROGRAMS = ROOT / "programs"

# a ring of 4 gates spikes one one-hot input per step into a plastic 2x4 table whose
# weights and tags keep changing (stochastic rounding, decay), with two trace settings
NET = f"""
steps: 40
populations:
  G: {{program: {PROGRAMS}/gate.uc, size: 4, init: {{kick: [1, 0, 0, 0]}}}}
  Ip: {{program: {PROGRAMS}/demo/onehot.uc, size: 4}}
  Op: {{program: {PROGRAMS}/demo/qout.uc, size: 2}}
connections:
  - {{from: G.fire, to: G.prev, type: ring, weight: 1}}
  - {{name: drive, from: G.fire, to: Ip.go, type: one_to_one, weight: 1}}
  - name: q
    from: Ip.s
    to: Op.q
    type: dense
    weight: [[10, -20, 30, -40], [5, 0, -5, 100]]
    learning:
      rounding: stochastic
      rule: ["dt = 2^-1*u0*y1 - 2^-2*t", "dw = 2^-2*x0*t - 2^-3*x0*w"]
inject:
  - {{step: 0, to: Op.set, value: 1}}
  - {{step: 0, to: Op.dy, value: 50, neurons: [0]}}
  - {{step: 0, to: Op.dy, value: -37, neurons: [1]}}
  - {{step: 20, to: Op.set, value: 1}}
  - {{step: 20, to: Op.dy, value: -60}}
"""
PROBES = ["q.w@3", "q.t@2", "q.y1@5", "drive.w@7", "q.w", "Op.last_q"]
STEPS = 40


def net(text=NET, tmp=None):
    return loads_network(text, str((tmp or ROOT / "programs") / "net.yaml"))


@functools.cache
def stepped():
    """The reference engine one step at a time, with no probes: after each step, the
    weights, tags, trace y1 and static weights read through the host interface."""
    sim = Simulation(net(), agents=3, seed=5, engine="reference")
    rows = []
    for _ in range(STEPS):
        sim.step()
        rows.append({"q.w": sim.weights("q"), "q.t": sim.tags("q"),
                     "q.y1": sim.traces("Op")[0], "drive.w": sim.weights("drive"),
                     "Op.last_q": sim.get("Op", "last_q")})
    return rows


def expected(key: str):
    base, _, every = key.partition("@")
    every = int(every or 1)
    at = [s for s in range(STEPS) if (s + 1) % every == 0]
    return np.array(at), np.stack([stepped()[s][base] for s in at])


def test_trajectories_match_stepping_one_step_at_a_time(engine):
    sim = Simulation(net(), agents=3, seed=5, engine=engine, probes=PROBES)
    sim.run(11)                                  # two calls: sampling spans the boundary
    sim.run(STEPS - 11)
    got = sim.connection_probe_arrays()
    assert list(got) == [k for k in PROBES if k != "Op.last_q"]
    for key, (at, values) in got.items():
        want_at, want = expected(key)
        np.testing.assert_array_equal(at, want_at, err_msg=key)
        np.testing.assert_array_equal(values, want, err_msg=key)
    assert got["q.w@3"][1].shape == (13, 3, 2, 4) and got["q.w@3"][1].dtype == np.int8
    assert got["q.y1@5"][1].shape == (8, 3, 2)
    np.testing.assert_array_equal(sim.probe_arrays()["Op.last_q"],
                                  np.stack([r["Op.last_q"] for r in stepped()]))
    # the trajectory is not trivial: the weights move, and differ between agents
    w = got["q.w"][1]
    assert len({a.tobytes() for a in w}) > 10
    assert not np.array_equal(w[-1, 0], w[-1, 1])
    np.testing.assert_array_equal(sim.connection_var("q", "w"), sim.weights("q"))


def test_auto_prefers_compiled_for_frequent_samples():
    assert auto_engines(100, plastic=True, sample_every=9)[0] == "compiled"
    assert auto_engines(100, plastic=True, sample_every=LANES_MIN_EVERY)[0] == "lanes"
    assert auto_engines(100, probes=True, sample_every=1)[0] == "lanes"   # records in C


def test_sampled_steps_count_from_the_start_across_calls():
    text = NET.replace("rounding: stochastic", "rounding: nearest")
    sim = Simulation(net(text), agents=1, engine="batched", probes=["q.w@4"])
    sim.run(10)
    at, values = sim.connection_probe_arrays()["q.w@4"]
    assert at.tolist() == [3, 7]
    sim.run(3)                               # step 11 completes a sample
    assert sim.connection_probe_arrays()["q.w@4"][0].tolist() == [3, 7, 11]
    for _ in range(3):
        sim.step()                           # the host's single steps sample too
    at, values = sim.connection_probe_arrays()["q.w@4"]
    assert at.tolist() == [3, 7, 11, 15] and values.shape == (4, 1, 2, 4)
    np.testing.assert_array_equal(values[-1], sim.weights("q"))


def test_file_forms(tmp_path):
    text = NET + "probes: [Op.last_q, q.w@3, {connection: q, var: t, every: 2}, " \
                 "{connection: drive, var: w}, q.w@3]\n"
    n = net(text)
    assert [p.key for p in n.probes] == ["Op.last_q"]
    assert [(p.key, p.conn, p.var, p.every) for p in n.connection_probes] == [
        ("q.w@3", "q", "w", 3), ("q.t@2", "q", "t", 2), ("drive.w", "drive", "w", 1)]


BAD_FILE = [
    ("{connection: qq, var: w}", "E1131", "no connection named 'qq'", "did you mean 'q'"),
    ("{connection: q, var: ww}", "E1131", "no variable 'ww'", "did you mean 'w'"),
    ("{connection: drive, var: t}", "E1131", "'drive' is not plastic", "it has: w"),
    ("{connection: q, var: w, every: 0}", "E1107", "outside", ""),
    ("{connection: q, var: w, evry: 2}", "E1105", "unknown key 'evry'",
     "did you mean 'every'"),
    ("q.w@0", "E1131", "whole number of steps", "CONN.VAR@EVERY"),
    ("q.w@", "E1131", "whole number of steps", ""),
    ("Op.last_q@2", "E1131", "'Op' is a population", ""),
    ("q.y4", "E1131", "no variable 'y4'", "it has: w, t, y1, y2, y3"),
    ("qq.w", "E1120", "no population or connection named 'qq'", "did you mean 'q'"),
    ("q", "E1131", "expected POP.NAME or CONN.VAR", "q.w, q.t"),
    ("Op.lastq", "E1120", "no register or port 'lastq'", "did you mean 'last_q'"),
]


@pytest.mark.parametrize("item, code, msg, note", BAD_FILE, ids=[b[0] for b in BAD_FILE])
def test_bad_probes_in_a_file(item, code, msg, note):
    text = NET + f"probes: [{item}]\n"
    with pytest.raises(DiagnosticError) as e:
        net(text)
    d = e.value.diagnostics[0]
    text_all = d.message + " ".join(d.notes)
    assert d.code == code, text_all
    assert msg in d.message and note in text_all, text_all
    assert d.span is not None and d.span.line == NET.count("\n") + 1


def test_a_name_that_is_both_is_refused_in_the_string_form():
    text = NET.replace("name: drive", "name: Op") + "probes: [Op.w]\n"
    with pytest.raises(DiagnosticError) as e:
        net(text)
    d = e.value.diagnostics[0]
    assert d.code == "E1132" and "'Op' names both a population and a connection" in d.message
    assert "{connection: Op, var: w}" in " ".join(d.notes)
    # the mapping form says which one it means
    n = net(NET.replace("name: drive", "name: Op") + "probes: [{connection: Op, var: w}]\n")
    assert [p.key for p in n.connection_probes] == ["Op.w"]
    with pytest.raises(ProbeError):
        Simulation(n, probes=["Op.w"])


@pytest.fixture
def netfile(tmp_path):
    f = tmp_path / "net.yaml"
    f.write_text(NET)
    return f


@pytest.mark.parametrize("probe, code, msg", [
    ("q.w@x", "E1131", "whole number of steps"),
    ("q.tt", "E1131", "did you mean 't'"),
    ("qx.w", "E1130", "did you mean 'q'"),
    ("Op.w", "E1130", "no register or port 'w'"),
])
def test_bad_probes_on_the_command_line(netfile, probe, code, msg):
    r = CliRunner().invoke(run, [str(netfile), "--probe", probe, "--engine", "batched"])
    assert r.exit_code == 1, r.output
    assert f"error[{code}]: --probe:" in r.output and msg in r.output, r.output
    assert "Traceback" not in r.output


def test_out_holds_the_samples_and_their_steps(netfile, tmp_path):
    d = tmp_path / "out"
    r = CliRunner().invoke(run, [str(netfile), "--agents", "3", "--seed", "5", "--out", str(d),
                                 "--engine", "batched",
                                 *[a for p in PROBES for a in ("--probe", p)]])
    assert r.exit_code == 0, r.output
    assert "probe q.w@3: shape (13, 3, 2, 4) (every 3 steps), last (agent 0, step 38)" \
        in r.output
    assert r.output.rstrip().endswith("wrote " + str(d) + "/probes.npz, weights.npz, "
                                                           "summary.json")
    z = np.load(d / "probes.npz")
    for key in PROBES[:-1]:
        want_at, want = expected(key)
        np.testing.assert_array_equal(z[key + ".steps"], want_at)
        np.testing.assert_array_equal(z[key], want)
    summary = json.loads((d / "summary.json").read_text())
    assert summary["connection_probes"]["q.t@2"] == {
        "connection": "q", "var": "t", "every": 2, "shape": [20, 3, 2, 4], "dtype": "int8"}
    assert summary["probes"] == {"Op.last_q": [STEPS, 3, 2]}
    umask = os.umask(0)
    os.umask(umask)
    for f in ("probes.npz", "weights.npz", "summary.json"):
        assert (d / f).stat().st_mode & 0o777 == 0o666 & ~umask, f
    assert sorted(os.listdir(d)) == ["probes.npz", "summary.json", "weights.npz"]
    # a run with no probes leaves no probes of the earlier run behind
    r = CliRunner().invoke(run, [str(netfile), "--out", str(d), "--engine", "batched"])
    assert r.exit_code == 0, r.output
    assert sorted(os.listdir(d)) == ["summary.json", "weights.npz"]


def test_probe_memory_is_stated_and_limited(netfile, tmp_path, monkeypatch):
    d = tmp_path / "out"
    r = CliRunner().invoke(run, [str(netfile), "--probe", "q.w", "--probe-memory", "1e-7",
                                 "--out", str(d)])
    assert r.exit_code == 1
    assert "error[E1133]" in r.output and "more than the limit" in r.output, r.output
    assert not d.exists()                     # refused before anything was made
    monkeypatch.setattr(run_mod, "PROBE_NOTE_BYTES", 1000)
    # 40 samples of 8 int8 weights and a step number: 640 bytes, no note
    r = CliRunner().invoke(run, [str(netfile), "--probe", "q.w", "--engine", "batched"])
    assert r.exit_code == 0 and "note" not in r.output, r.output
    r = CliRunner().invoke(run, [str(netfile), "--probe", "q.w", "--agents", "200",
                                 "--engine", "batched"])
    assert r.exit_code == 0, r.output
    assert "note: the probes of this run will hold" in r.output
    sim = Simulation(net(netfile.read_text(), netfile.parent), agents=200, probes=["q.w"])
    assert sim.probe_bytes(40) == 40 * (200 * 8 + 8)
    sim.probe_limit = 1000
    with pytest.raises(DiagnosticError) as e:
        sim.run(40)
    assert e.value.diagnostics[0].code == "E1133" and sim.step_count == 0


def _ucc(*args) -> list[str]:
    return [sys.executable, "-m", "ucc.cli", "run", *args]


def _complete(d: Path):
    summary = json.loads((d / "summary.json").read_text())
    z = np.load(d / "probes.npz")
    assert z["q.w@3"].shape == tuple(summary["connection_probes"]["q.w@3"]["shape"])
    assert np.load(d / "weights.npz")["q"].shape == (1, 2, 4)


def test_a_closed_stdout_loses_no_file(netfile, tmp_path):
    """stdout is a pipe whose reader is gone before the first line: the files are
    written all the same, and the command exits 141 without a word on stderr."""
    for extra in ([], ["--trace"]):
        d = tmp_path / f"out{len(extra)}"
        r, w = os.pipe()
        os.close(r)
        p = subprocess.run(_ucc(str(netfile), "--probe", "q.w@3", "--out", str(d), *extra),
                           stdout=w, stderr=subprocess.PIPE, cwd=ROOT, check=False)
        os.close(w)
        assert p.returncode == 141, p.stderr.decode()
        assert p.stderr == b""
        _complete(d)
    # with nothing to write, a traced run stops at once
    r, w = os.pipe()
    os.close(r)
    p = subprocess.run(_ucc(str(netfile), "--trace", "--steps", "100000"), stdout=w,
                       stderr=subprocess.PIPE, cwd=ROOT, timeout=60, check=False)
    os.close(w)
    assert p.returncode == 141 and p.stderr == b""


def test_head_minus_one(netfile, tmp_path):
    """`ucc run net.yaml --out D | head -1`: the first line arrives, D is complete."""
    d = tmp_path / "out"
    cmd = shlex.join(_ucc(str(netfile), "--probe", "q.w@3", "--out", str(d)))
    p = subprocess.run(["bash", "-c", cmd + ' | head -1; echo "${PIPESTATUS[0]}" >&2'],
                       capture_output=True, cwd=ROOT, timeout=120, check=False)
    assert p.stdout.decode().startswith("ran ") and p.stdout.count(b"\n") == 1
    # 0 if every line was in the pipe before head went away, else 141; never a traceback
    assert p.stderr.strip() in (b"0", b"141"), p.stderr
    _complete(d)

"""`ucc run` end to end, and every engine (the ``engine`` fixture) on every network in
programs/."""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from vm import Simulation, load_network
from ucc.cli.run import run

ROOT = Path(__file__).resolve().parents[2]
RING = ROOT / "programs" / "ring_relay.yaml"
NETS = sorted((ROOT / "programs").glob("*.yaml"))


def run_network(path, engine):
    """The final state and the probes of a few turns of the ring of ``path`` (the
    reference interpreter is slow on big circuits), 2 agents, in one run() call."""
    net = load_network(path)
    steps = min(net.steps or 60, 4 * net.gating.period if net.gating else 60)
    sim = Simulation(net, agents=2, seed=4, engine=engine)
    sim.run(steps)
    return sim.snapshot(), sim.probe_arrays()


@functools.cache
def reference_run(path):
    """The reference's run_network, once per network (the reference's own test)."""
    return run_network(path, "reference")


@pytest.mark.parametrize("path", NETS, ids=[p.name for p in NETS])
def test_engines_agree_on_every_network(path, engine):
    ref = reference_run(path)
    snaps = [ref, ref if engine == "reference" else run_network(path, engine)]
    for part in (0, 1):
        a, b = snaps[0][part], snaps[1][part]
        assert a.keys() == b.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_ring_of_nine_gates_runs_identically_on_every_engine(tmp_path, engine):
    outs = []
    for e in ("reference", engine):
        d = tmp_path / f"{e}-{len(outs)}"
        r = CliRunner().invoke(run, [str(RING), "--updates", "4", "--agents", "3",
                                     "--seed", "7", "--engine", e, "--out", str(d)])
        assert r.exit_code == 0, r.output
        assert "36 steps x 3 agent(s) x 18 neurons" in r.output
        outs.append(dict(np.load(d / "probes.npz")))
    a, b = outs
    assert a.keys() == b.keys() == {"R.held", "G.fire"}
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    fire = a["G.fire"][:, 0, :]                    # (steps, 9): one gate per step, in order
    assert (fire.sum(axis=1) == 1).all()
    assert (fire.argmax(axis=1) == np.arange(36) % 9).all()
    held = a["R.held"]
    assert held[0, 1, 3] == 100 * 8 + 3            # agent 1 has seed 8
    # relay k is gated at steps 9u + k + 1: after 36 steps relay 4 has shifted 4 times
    # (it holds relay 0's start value), relay 8 only 3 times (relay 5's)
    assert held[-1, 0, 4] == 700 + 0 and held[-1, 0, 8] == 700 + 5


def test_trace_prints_instructions_with_source_lines():
    r = CliRunner().invoke(run, [str(RING), "--steps", "1", "--trace"])
    assert r.exit_code == 0, r.output
    assert "step 0" in r.output and "G[0]" in r.output
    assert "send fire" in r.output and "spike 1" in r.output
    assert "gate.uc:21" in r.output and "send(fire, 1)" in r.output


def test_usage_errors_exit_2():
    assert CliRunner().invoke(run, [str(RING), "--steps", "1", "--updates", "1"]).exit_code == 2
    assert CliRunner().invoke(run, [str(RING), "--trace", "--engine", "batched"]).exit_code == 2


def test_bad_probe_and_missing_gating(tmp_path):
    r = CliRunner().invoke(run, [str(RING), "--steps", "1", "--probe", "R.hold"])
    assert r.exit_code == 1 and "did you mean 'held'" in r.output
    f = tmp_path / "net.yaml"
    f.write_text(RING.read_text().replace("gating:\n  population: G\n  period: 9\n", "")
                 .replace("program: gate.uc", f"program: {ROOT}/programs/gate.uc")
                 .replace("program: relay.uc", f"program: {ROOT}/programs/relay.uc"))
    r = CliRunner().invoke(run, [str(f), "--updates", "2"])
    assert r.exit_code == 1 and "gating" in r.output


OVERFLOW_UC = """neuron ov
state x: i24 = 8000000
x = x + 100000
end
"""


def test_strict_overflow_fault_names_population_neuron_line_step(tmp_path, engine):
    (tmp_path / "ov.uc").write_text(OVERFLOW_UC)
    f = tmp_path / "net.yaml"
    f.write_text("populations:\n  A: {program: ov.uc, size: 3}\nsteps: 10\n")
    r = CliRunner().invoke(run, [str(f)])
    assert r.exit_code == 0 and "A.x: 3" in r.output          # counted, not fatal
    r = CliRunner().invoke(run, [str(f), "--strict", "--engine", engine])
    assert r.exit_code == 1
    assert "population 'A' neuron 0 (agent 0) at step 3" in r.output
    assert "ov.uc:3" in r.output and "x = x + 100000" in r.output


def test_a_fault_shows_the_objects_own_source_line_when_the_file_is_gone(tmp_path):
    import subprocess
    import sys
    src = tmp_path / "ov.uc"
    src.write_text(OVERFLOW_UC)
    # compiled in another process: this one has never read the source
    subprocess.run([sys.executable, "-m", "ucc.cli", "compile", str(src), "-o",
                    str(tmp_path / "ov.ucx")], check=True, timeout=120)
    src.unlink()
    f = tmp_path / "net.yaml"
    f.write_text("populations:\n  A: {program: ov.ucx, size: 1}\nsteps: 10\n")
    r = CliRunner().invoke(run, [str(f), "--strict", "--engine", "reference"])
    assert r.exit_code == 1
    assert "ov.uc:3" in r.output and "3 | x = x + 100000" in r.output    # the line, shown


def test_a_supplied_line_costs_no_memory_for_its_number(tmp_path):
    """An object may name any line number (a crafted one: 10^12): nothing is allocated
    for the lines before it."""
    from ucc.diag import SourceCache
    c = SourceCache()
    c.supply(str(tmp_path / "gone.uc"), 10 ** 12, "x = 1")
    assert c.line(str(tmp_path / "gone.uc"), 10 ** 12) == "x = 1"
    assert c.line(str(tmp_path / "gone.uc"), 3) is None


def test_cycle_budget_fault(tmp_path, engine):
    # 86 mulsh (3 cycles) > 256 (few instructions: a long program's C++ compiles slowly)
    body = "\n".join("x = mulsh(x, x, 1)" for _ in range(86))
    (tmp_path / "slow.uc").write_text(f"neuron slow\nstate x: i24 = 1\n{body}\nend\n")
    f = tmp_path / "net.yaml"
    f.write_text("populations:\n  A: {program: slow.uc, size: 2}\nsteps: 2\n")
    r = CliRunner().invoke(run, [str(f), "--engine", engine])
    assert r.exit_code == 1, r.output
    assert "cycle budget of 256 exceeded" in r.output and "at step 0" in r.output


def test_ucx_programs_and_huge_runs(tmp_path, monkeypatch):
    from ucc.backend import objfile
    from ucc.frontend import compile_file
    from ucc.profile import default_profile
    for name in ("gate", "relay"):
        obj = compile_file(str(ROOT / "programs" / f"{name}.uc"), default_profile())
        objfile.save(obj, tmp_path / f"{name}.ucx")
    f = tmp_path / "net.yaml"
    f.write_text(RING.read_text().replace("gate.uc", "gate.ucx").replace("relay.uc", "relay.ucx"))
    d1, d2 = tmp_path / "a", tmp_path / "b"
    assert CliRunner().invoke(run, [str(f), "--out", str(d1)]).exit_code == 0
    assert CliRunner().invoke(run, [str(RING), "--out", str(d2)]).exit_code == 0
    a, b = np.load(d1 / "probes.npz"), np.load(d2 / "probes.npz")
    np.testing.assert_array_equal(a["R.held"], b["R.held"])
    import vm.sim
    monkeypatch.setattr(vm.sim, "machine_memory", lambda: (8 << 30, "a test's 8 GiB"))
    r = CliRunner().invoke(run, [str(f), "--agents", "16777216"])       # 2^24: the most
    assert r.exit_code == 1 and "GiB" in r.output and "Traceback" not in r.output
    assert "error[E1134]" in r.output                  # more than this machine allows
    r = CliRunner().invoke(run, [str(f), "--agents", "100000000"])
    assert r.exit_code == 2 and "1<=x<=16777216" in r.output


def test_init_expression_runtime_error_is_a_diagnostic(tmp_path):
    f = tmp_path / "net.yaml"
    f.write_text(RING.read_text().replace('"seed * 100 + i"', '"100 // (seed - 1)"')
                 .replace("program: gate.uc", f"program: {ROOT}/programs/gate.uc")
                 .replace("program: relay.uc", f"program: {ROOT}/programs/relay.uc"))
    r = CliRunner().invoke(run, [str(f), "--steps", "1"])          # seed 1: division by 0
    assert r.exit_code == 1 and "populations.R.init.held" in r.output and ":21:" in r.output


def test_progress_bar_and_summary():
    r = CliRunner().invoke(run, [str(ROOT / "programs" / "qloop_demo.yaml"), "--updates", "3",
                                 "--agents", "5", "--progress"])
    assert r.exit_code == 0, r.output
    assert "neuron-updates/s" in r.output and "step/s" in r.output      # tqdm's rate

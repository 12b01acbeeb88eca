"""A run's cost is known before it is paid (vm.cost): a run that does not fit the machine
is refused at once with the parts that make it big (E1134), structure beyond the VM's
bounds is refused at the list that holds it (E1124), step counts beyond the VM's counter
are diagnostics, a C build that would take long is skipped by engine="auto" and
announced when asked for, and a large network file is parsed by libyaml and said to be
read."""
from __future__ import annotations

import numpy as np
import pytest

from benchmarks.scaling import network as dense_network
from benchmarks.scaling import one as measure_run
from tests.adversarial.test_readers import deadline
from tests.support.golden import ROOT, run_cli
from vm import cost as vm_cost
from vm import loader
from vm import sim as vm_sim
from vm import yamlnode
from vm.loader import load_network
from vm.state import State

RELAY = ROOT / "programs" / "relay.uc"
SHIPPED = sorted((ROOT / "programs").glob("*.yaml"))


def _write(tmp_path, text: str, name: str = "net.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("path", SHIPPED[::3], ids=lambda p: p.name)
@pytest.mark.parametrize("agents", [1, 7])
def test_the_estimate_bounds_the_state_from_above(path, agents):
    net = load_network(path)
    st = State(net, agents, 0)
    arrays = [a for ps in st.pops.values() for a in vars(ps).values()
              if isinstance(a, np.ndarray)]
    arrays += [a for cs in st.conns for a in (cs.W, cs.T, cs.D, cs.TX, cs.TY, cs.mask)
               if isinstance(a, np.ndarray)] + [h for cs in st.conns for h in cs.H.values()]
    held = sum(a.nbytes for a in arrays) + sum(c.weights.nbytes for c in net.connections)
    est = vm_cost.estimate(net, agents).total("reference")
    assert held <= est <= 3 * held + 64 * 1024, (held, est)


def test_a_run_larger_than_the_machine_is_refused_at_once(tmp_path, monkeypatch):
    monkeypatch.setattr(vm_sim, "machine_memory", lambda: (4 << 30, "a test's limit"))
    net = _write(tmp_path, f"populations:\n  A: {{program: {RELAY}, size: 200000}}\n"
                           f"  B: {{program: {RELAY}, size: 1000}}\n")
    with deadline(10):
        r = run_cli(["run", str(net), "--steps", "1", "--agents", "100"])
    assert r.exit_code == 1
    assert "error[E1134]" in r.output and "a test's limit" in r.output
    assert "population 'A' (200,000 neurons)" in r.output
    assert "E0999" not in r.output
    r = run_cli(["run", str(net), "--steps", "1", "--agents", "2", "--engine", "batched"])
    assert r.exit_code == 0, r.output


def test_probes_that_overflow_the_machine_are_refused_before_the_run(tmp_path, monkeypatch):
    monkeypatch.setattr(vm_sim, "machine_memory", lambda: (1 << 30, "a test's limit"))
    net = _write(tmp_path, f"populations:\n  A: {{program: {RELAY}, size: 1000}}\n"
                           "probes: [A.held]\n")
    with deadline(10):
        r = run_cli(["run", str(net), "--steps", "1000000", "--engine", "batched"])
    assert r.exit_code == 1 and "error[E1134]" in r.output, r.output
    assert "the probes of 1,000,000 steps" in r.output


@pytest.mark.parametrize("key, limit, line", [
    ("populations", "MAX_POPULATIONS", "  P{i}: {{program: {relay}, size: 1}}"),
    ("inject", "MAX_INJECTS", "  - {{step: {i}, to: P0.value, value: 1}}"),
    ("probes", "MAX_PROBES", "  - P0.held"),
    ("connections", "MAX_CONNECTIONS",
     "  - {{from: P0.held_out, to: P0.value, type: one_to_one, weight: 1}}")])
def test_structure_beyond_the_bounds_is_refused_at_its_list(tmp_path, monkeypatch, key,
                                                            limit, line):
    monkeypatch.setattr(loader, limit, 3)
    body = [f"populations:\n  P0: {{program: {RELAY}, size: 1}}"]
    items = [line.format(i=i, relay=RELAY) for i in range(1, 5)]
    if key == "populations":
        body[0] += "\n" + "\n".join(items)
    else:
        body.append(f"{key}:\n" + "\n".join(items))
    net = _write(tmp_path, "\n".join(body) + "\n")
    r = run_cli(["map", str(net)])
    assert r.exit_code == 1, r.output
    assert "error[E1124]" in r.output and "more than the 3 a network may have" in r.output
    assert f"net.yaml:{2 if key == 'populations' else 4}:3:" in r.output     # the list


def test_step_counts_beyond_the_counter_are_diagnostics(tmp_path):
    net = _write(tmp_path, f"populations:\n  A: {{program: {RELAY}, size: 2}}\n")
    r = run_cli(["run", str(net), "--steps", str(10 ** 24)])
    assert r.exit_code == 1 and "error[E1130]" in r.output and "2^48" in r.output
    bad = _write(tmp_path, f"populations:\n  A: {{program: {RELAY}, size: 2}}\n"
                           f"inject:\n  - {{step: {10 ** 30}, to: A.value, value: 5}}\n",
                 "inj.yaml")
    r = run_cli(["run", str(bad), "--steps", "3"])
    assert r.exit_code == 1 and "error[E1107]" in r.output and "E0999" not in r.output


def _slow_compiler(monkeypatch):
    """The cost model's compile time per byte, made such that any build is slow."""
    for engine in ("compiled", "lanes"):
        monkeypatch.setitem(vm_cost.COMPILE_SECONDS_PER_BYTE, engine, 1.0)


def test_auto_skips_a_slow_build_and_says_so(tmp_path, monkeypatch):
    monkeypatch.setenv("UCC_CACHE", str(tmp_path / "cache"))
    _slow_compiler(monkeypatch)
    r = run_cli(["run", str(ROOT / "programs" / "ring_relay.yaml"), "--steps", "9"])
    assert r.exit_code == 0, r.output
    assert "would take long to build" in r.stderr and "(batched engine)" in r.stdout
    assert "ucc run --engine lanes builds it" in r.stderr    # lanes first: it has probes


def test_an_explicit_slow_build_is_announced(tmp_path, monkeypatch):
    monkeypatch.setenv("UCC_CACHE", str(tmp_path / "cache"))
    _slow_compiler(monkeypatch)
    r = run_cli(["run", str(ROOT / "programs" / "ring_relay.yaml"), "--steps", "9",
                 "--engine", "compiled"])
    assert r.exit_code == 0, r.output
    assert "ucc: building the compiled engine:" in r.stderr
    assert "(compiled engine)" in r.stdout


def test_map_prints_the_cost(tmp_path):
    r = run_cli(["map", "qlearn", "--agents", "10000", "--steps", "90"])
    assert r.exit_code == 0, r.output
    assert "cost of a run of 10,000 agent(s) x 90 steps" in r.stdout
    assert "synapses: 678 (144 plastic)" in r.stdout
    assert "this machine allows" in r.stdout and "generated source: compiled" in r.stdout


def test_a_large_network_file_is_parsed_by_libyaml_and_announced(tmp_path, monkeypatch):
    if not yamlnode.C_LOADER:
        pytest.skip("PyYAML without libyaml")
    path = ROOT / "programs" / "qlearn.yaml"
    small = load_network(path)
    monkeypatch.setattr(yamlnode, "BIG_YAML_CHARS", 0)
    monkeypatch.setattr(yamlnode, "SAY_YAML_CHARS", 0)
    big = load_network(path)
    assert list(big.populations) == list(small.populations)
    assert [c.name for c in big.connections] == [c.name for c in small.connections]
    assert all((a.weights == b.weights).all() for a, b in zip(big.connections,
                                                              small.connections))
    r = run_cli(["map", str(path)])
    assert r.exit_code == 0 and "ucc: reading" in r.stderr and "MB of YAML" in r.stderr
    bad = _write(tmp_path, "populations:\n  A: {program: x.uc, size: [1, 2}\n")
    r = run_cli(["map", str(bad)])
    assert r.exit_code == 1 and "net.yaml:2:" in r.output and "error[E1101]" in r.output
    deep = _write(tmp_path, "populations:\n  A: " + "[" * 150 + "]" * 150 + "\n", "deep.yaml")
    r = run_cli(["map", str(deep)])
    assert r.exit_code == 1 and "deep.yaml:2:" in r.output, r.output
    assert "nested more than 100 deep" in r.output and "E0999" not in r.output


def test_a_dense_layer_of_16m_synapses_runs_on_lanes_within_1_gb(tmp_path):
    net = dense_network(tmp_path, 4096)
    got = measure_run(net, "lanes", 2, 100, 120, tmp_path / "cache")
    assert got is not None, "the run failed or timed out"
    seconds, peak_mib = got
    assert seconds < 20, seconds            # measured: 2.6 s (84 s before issue 19)
    assert peak_mib < 1024, peak_mib        # measured: 453 MiB (7.1 GB, then 1,133 MiB)


def test_an_explicit_layer_of_16m_synapses_from_npy_tables_runs_within_1_gb(tmp_path):
    net = dense_network(tmp_path, 4096, "explicit")
    got = measure_run(net, "compiled", 1, 100, 120, tmp_path / "cache")  # 1 agent: compiled
    assert got is not None, "the run failed or timed out"
    seconds, peak_mib = got
    assert seconds < 20, seconds            # measured: 2.9 s
    assert peak_mib < 1024, peak_mib        # measured: 445 MiB


def test_memory_that_runs_out_anyway_is_a_diagnostic(tmp_path, monkeypatch):
    def no_memory(*args, **kwargs):
        raise MemoryError("Unable to allocate 247. MiB for an array")
    monkeypatch.setattr(vm_sim, "State", no_memory)
    r = run_cli(["run", str(ROOT / "programs" / "ring_relay.yaml"), "--steps", "1"])
    assert r.exit_code == 1
    assert "error[E0919]: out of memory (Unable to allocate 247. MiB" in r.output
    assert "E0999" not in r.output


@pytest.mark.parametrize("version", [1, 2])
def test_the_cgroup_limit_is_the_smallest_on_the_way_up(tmp_path, version):
    proc = tmp_path / "cgroup"
    if version == 2:
        proc.write_text("0::/user/job\n")
        base, name = tmp_path / "sys", "memory.max"
    else:
        proc.write_text("4:memory:/user/job\n3:cpu:/\n")
        base, name = tmp_path / "sys" / "memory", "memory.limit_in_bytes"
    (base / "user" / "job").mkdir(parents=True)
    (base / name).write_text("max\n" if version == 2 else "9223372036854771712\n")
    (base / "user" / name).write_text("3000000000\n")
    (base / "user" / "job" / name).write_text("max\n" if version == 2 else "5000000000\n")
    assert vm_cost.cgroup_limit(str(proc), str(tmp_path / "sys")) == 3_000_000_000
    (base / "user" / name).unlink()
    want = None if version == 2 else 5_000_000_000
    assert vm_cost.cgroup_limit(str(proc), str(tmp_path / "sys")) == want
    assert vm_cost.cgroup_limit(str(tmp_path / "none"), str(tmp_path / "sys")) is None

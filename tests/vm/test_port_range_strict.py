"""``--strict`` traps an input port's accumulator outside the port's declared range
(E1503, vm.semantics.outside_port_range), on every engine, at the same step,
population, agent and neuron as the reference, and in the same order as the other
faults: a neuron's step begins with the check, before its instructions."""
from __future__ import annotations

import textwrap

import pytest

from tests.support.diff import assert_same
from tests.support.vmbuild import run_engines
from vm.loader import loads_network

DRIVER = """\
neuron drv
out o
state v: i24 = 0
send(o, v)
"""

# 's = s + drive' wraps (an overflow event) when s starts near the top of i24
RECEIVER = """\
neuron recv
in gate
in drive: {lo}..1000
out o
state s: i24 = 0
{gate}s = s + drive
send(o, s)
"""


def net_of(tmp_path, v, s=0, lo=-1000, gated=False, agents=3):
    """D (3 neurons, v: its register, a list or an init expression) drives X.drive one
    to one with weight 1; X starts with s.  ``gated``: X's program begins with the usual
    gate test on a port that a silent one-neuron G feeds (all of X's gates are 0)."""
    (tmp_path / "drv.uc").write_text(DRIVER)
    (tmp_path / "recv.uc").write_text(RECEIVER.format(
        lo=lo, gate="if gate == 0 {\n    end\n}\n" if gated else ""))
    (tmp_path / "silent.uc").write_text("neuron silent\nout o\nstate z: i24 = 0\n"
                                        "if z != 0 {\n    send(o, z)\n}\n")
    text = textwrap.dedent(f"""\
        populations:
          D: {{program: drv.uc, size: 3, init: {{v: {v!r}}}}}
          X: {{program: recv.uc, size: 3, init: {{s: {s!r}}}}}
          G: {{program: silent.uc, size: 1}}
        connections:
          - {{from: D.o, to: X.drive, type: one_to_one, weight: 1}}
          - {{from: G.o, to: X.gate, type: dense, weight: 1}}
        """)
    path = tmp_path / "net.yaml"
    path.write_text(text)
    return loads_network(text, str(path))


TOP = (1 << 23) - 1


@pytest.mark.parametrize("case,v,s,expect", [
    # agent k's driver neuron i sends k * 700 + 10 i: agent 2 (1400..1420) breaks 1000 first
    ("lowest agent", "agent * 700 + i * 10", 0, ("port", 2, 0, 1400)),
    # within one agent the lowest neuron: neurons 1 and 2 break it, 1 is reported
    ("lowest neuron", [5, 1001, 2000], 0, ("port", 0, 1, 1001)),
    # below the range, too
    ("below", [5, -1001, 0], 0, ("port", 0, 1, -1001)),
    # neuron 0's add overflows at step 1 before neuron 1's step begins: the overflow
    ("overflow first", [10, 2000, 0], [TOP - 5, 0, 0], ("overflow", 0, 0, None)),
    # neuron 0's port is checked before neuron 1's add runs: the port
    ("port first", [2000, 10, 0], [0, TOP - 5, 0], ("port", 0, 0, 2000)),
])
def test_port_fault_agrees(tmp_path, engine, case, v, s, expect):
    net = net_of(tmp_path, v, s)
    ref, other = run_engines(net, 3, strict=True, agents=3, engines=("reference", engine))
    kind, agent, neuron, value = expect
    f = ref[1]
    assert f is not None and (f[0], f[1], f[3], f[2], f[4]) == (kind, "X", agent, neuron, 1)
    if kind == "port":
        assert f[6] == f"input port 'drive' holds {value}, outside its declared range -1000..1000"
        op = net.populations["X"].program.ops[f[5]]      # the first word reading 'drive'
        assert (op.ins.mnemonic, op.port) == ("rdin", 1)
    assert_same(ref, other)


def test_gated_program_is_checked_with_its_gate_off(tmp_path, engine):
    """The gate prefix ('if gate == 0 { end }') does not hide a port's value: the lanes
    and compiled engines' gate shortcuts come after the check."""
    net = net_of(tmp_path, [0, 0, 3000], gated=True)
    ref, other = run_engines(net, 3, strict=True, agents=2, engines=("reference", engine))
    assert ref[1] is not None and ref[1][:5] == ("port", "X", 2, 0, 1)
    assert_same(ref, other)


def test_no_fault_without_strict_or_in_range(tmp_path, engine):
    net = net_of(tmp_path, [5, 1001, 2000])
    ref, other = run_engines(net, 3, strict=False, agents=2, engines=("reference", engine))
    assert ref[1] is None
    assert_same(ref, other)
    net = net_of(tmp_path, [-1000, 1000, 0])
    ref, other = run_engines(net, 3, strict=True, agents=2, engines=("reference", engine))
    assert ref[1] is None
    assert_same(ref, other)


def test_zero_never_faults_a_range_without_zero(tmp_path, engine):
    """'in drive: 5..1000': 0 (nothing arrived, or a send of 0) is no fault; 3 is."""
    net = net_of(tmp_path, [0, 7, 0], lo=5)
    ref, other = run_engines(net, 3, strict=True, agents=2, engines=("reference", engine))
    assert ref[1] is None
    assert_same(ref, other)
    net = net_of(tmp_path, [0, 7, 3], lo=5)
    ref, other = run_engines(net, 3, strict=True, agents=2, engines=("reference", engine))
    assert ref[1] is not None and ref[1][:5] == ("port", "X", 2, 0, 1)
    assert_same(ref, other)


def test_run_strict_reports_e1503(tmp_path):
    from tests.support.golden import run_cli
    net_of(tmp_path, [5, 1001, 2000])
    r = run_cli(["run", str(tmp_path / "net.yaml"), "--strict", "--steps", "3",
                 "--engine", "reference"])
    assert r.exit_code == 1
    assert ("error[E1503]: run-time fault: input port 'drive' holds 1001, outside its "
            "declared range -1000..1000 in population 'X' neuron 1 (agent 0) at step 1"
            ) in r.stderr
    assert "recv.uc:6:" in r.stderr                # the line that reads the port
    r = run_cli(["run", str(tmp_path / "net.yaml"), "--steps", "3", "--engine", "reference"])
    assert r.exit_code == 0, r.stderr

"""The learning engine: the paper's two rules, exact order-free sums, and Lava's traps."""
from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ucc.diag import DiagnosticError
from vm import Simulation, load_network, loads_network
from vm.rule import parse_rule
from tests.support.vmbuild import P

ROOT = Path(__file__).resolve().parents[2]
QWRITE = ROOT / "programs" / "qwrite.yaml"
WLO, WHI = P.weight_range
TLO, THI = P.trace_range


def qwrite_sim(engine, agents):
    net = load_network(QWRITE)
    net.injects = []
    return Simulation(net, agents=agents, seed=3, engine=engine)


# the engine fixture's value is a name: the same for every example
@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data(), col=st.integers(0, 3))
def test_paper_rules_write_target_in_one_update(data, col, engine):
    agents = 3
    old = np.array(data.draw(st.lists(st.integers(WLO, WHI), min_size=agents * 8,
                                      max_size=agents * 8))).reshape(agents, 2, 4)
    # any target the trace can reach in one update: |target - old| <= trace range
    delta = np.array(data.draw(st.lists(st.integers(TLO, THI), min_size=agents * 2,
                                        max_size=agents * 2))).reshape(agents, 2)
    target = np.clip(old[:, :, col] + delta, WLO, WHI)
    dy = target - old[:, :, col]
    sim = qwrite_sim(engine, agents)
    sim.state.conns[0].W[...] = old
    sim.inject("Op", "set", 1)
    sim.inject("Op", "dy", dy)                 # step 0: Op sets y1 = target - old
    sim.step()
    sim.inject("Ip", "go", 1, neurons=[col])   # step 1: input `col` spikes
    sim.step()
    sim.step()                                 # step 2: x0 = 1 on column col -> update
    W = sim.weights("qtable")
    expect = old.copy()
    expect[:, :, col] = target
    np.testing.assert_array_equal(W, expect)
    np.testing.assert_array_equal(sim.tags("qtable")[:, :, col], 2 * dy)
    # the Q-value read at step 2 used the old weight; the next read sees the target
    np.testing.assert_array_equal(sim.get("Op", "last_q"), np.where(old[:, :, col] != 0,
                                                                   old[:, :, col], 0))


def test_qwrite_yaml_runs_the_same_on_every_engine(engine):
    out = []
    for e in ("reference", engine):
        sim = Simulation(load_network(QWRITE), engine=e)
        sim.run(4)
        out.append(sim.weights("qtable"))
    np.testing.assert_array_equal(out[0], out[1])
    assert (out[0][0, :, 2] == -77).all() and (np.delete(out[0][0], 2, axis=1) == -127).all()


def _one_synapse(rule_lines, t0=0, w0=0, y1=0, x0=1, rounding="nearest", agents=1,
                 engine="batched", steps=1):
    """Run one 1x1 plastic synapse for `steps` steps with a fixed post trace y1."""
    rules = "\n".join(f"        - \"{r}\"" for r in rule_lines)
    text = f"""
populations:
  A: {{program: demo/onehot.uc, size: 1}}
  B: {{program: demo/qout.uc, size: 1}}
connections:
  - name: c
    from: A.s
    to: B.q
    type: dense
    weight: {w0}
    learning:
      tag: {t0}
      rounding: {rounding}
      rule:
{rules}
"""
    net = loads_network(text, str(ROOT / "programs" / "x.yaml"))
    sim = Simulation(net, agents=agents, seed=9, engine=engine)
    sim.state.pops["B"].traces[0] = y1
    for s in range(steps):
        if x0:
            sim.state.pops["A"].sent[0] = True      # spike delivered at the next step
        sim.step()
    return sim.weights("c")[:, 0, 0], sim.tags("c")[:, 0, 0]


def test_tag_is_updated_before_weight(engine):
    w, t = _one_synapse(["dt = 2*u0*y1 - u0*t", "dw = x0*t"], t0=5, w0=0, y1=7,
                        engine=engine, steps=1)
    assert t[0] == 14 and w[0] == 14        # dw saw the new tag (14), not the old one (5)


def test_sum_is_exact_and_order_free(engine):
    # Lava saturates after each product, so the order decides the result; here
    # every order gives the exact sum 2*t + 2*t - 4*t + 3 = 3 (t = 100).
    results = set()
    terms = ["2*t", "2*t", "-4*t", "3"]
    for perm in itertools.permutations(terms):
        body = " + ".join(perm).replace("+ -", "- ")
        w, _ = _one_synapse([f"dw = {body}"], t0=100, w0=0, engine=engine, steps=1)
        results.add(int(w[0]))
    assert results == {3}
    rules = {parse_rule("dw = " + " + ".join(p).replace("+ -", "- "), P).terms
             for p in itertools.permutations(terms)}
    assert len(rules) == 1


def test_rounding_nearest_once(engine):
    # three halves: exact sum 1.5 -> 2 (rounded once), not 0+0+0 or 1+1+1
    w, _ = _one_synapse(["dw = 2^-1*x0 + 2^-1*x0 + 2^-1*x0"], engine=engine, steps=2)
    assert w[0] == 2 * 2                    # two steps, each +round(1.5) = +2


def test_saturated_once_to_weight_range():
    w, _ = _one_synapse(["dw = 100*x0 + 100*x0 - 150*x0"], w0=100, steps=1)
    assert w[0] == 127                       # 100 + 50 -> 150 -> saturates to 127 once


def test_stochastic_rounding_is_seeded_and_fair(engine):
    agents = 4000
    w, _ = _one_synapse(["dw = 2^-2*x0"], rounding="stochastic", agents=agents, steps=1,
                        engine=engine)
    frac = (w != 0).mean()                   # one update with a spike: P(1) = 1/4
    assert 0.22 < frac < 0.28
    w2, _ = _one_synapse(["dw = 2^-2*x0"], rounding="stochastic", agents=agents, steps=1,
                         engine=engine)
    np.testing.assert_array_equal(w, w2)     # same seed, same draws
    r, _ = _one_synapse(["dw = 2^-2*x0"], rounding="stochastic", agents=50, steps=1,
                        engine="reference")
    np.testing.assert_array_equal(r, w[:50])  # agent k draws the same alone or in a batch


def test_u10_is_one_name_not_u1_times_0():
    rule = parse_rule("dw = u10*x0", P)
    assert rule.terms[0].vars == ("u10", "x0")
    # u10 = 1 only on steps that are multiples of 1024
    w, _ = _one_synapse(["dw = u10*x0"], steps=3)
    assert w[0] == 1                          # step 0 only; steps 1, 2 are not multiples
    w, _ = _one_synapse(["dw = u0*x0"], steps=3)
    assert w[0] == 3
    w, _ = _one_synapse(["dw = u1*x0"], steps=3)
    assert w[0] == 2                          # steps 0 and 2
    with pytest.raises(DiagnosticError):
        parse_rule("dw = u1 0*x0", P)         # two tokens: a syntax error, never u1*0
    with pytest.raises(DiagnosticError):
        parse_rule("dw = u01*x0", P)


@pytest.mark.parametrize("text, col, what", [
    ("dw = 1.5*x0", 7, "unexpected character '.'"),
    ("dw = 2^x*t", 8, "unexpected"),
    ("dw = 0x10*t", 7, "unexpected"),
    ("dw = 2^", 8, "ends too early"),
    ("dw = 3^2*t", 6, "only powers of two"),
    ("dw = 2u0", 7, "unexpected 'u0'"),
    ("dw = z1*t", 6, "unknown variable 'z1'"),
    ("dw = x3*t", 6, "pre-synaptic trace 'x3' does not exist"),
    ("dw = y0*sgn(q)", 13, "unknown variable 'q'"),
    ("dw = x0*(w + 5000)", 14, "constant 5000"),
    ("dx = x0", 1, "dw, dt and dd"),
    ("dw = y9", 6, "y1..y3"),
    ("dq = x0", 1, "unknown rule target"),
    ("dw = 2^-99*x0", 8, "exponent"),
    ("dw = x0 *", 10, "ends too early"),
])
def test_bad_rules_are_positioned_diagnostics(text, col, what):
    with pytest.raises(DiagnosticError) as e:
        parse_rule(text, P)
    d = e.value.diagnostics[0]
    assert what in d.message
    assert d.span.col == col, (d.span, d.message)


def test_rule_error_in_yaml_points_inside_the_string(tmp_path):
    (tmp_path / "a.uc").write_text((ROOT / "programs/demo/onehot.uc").read_text())
    (tmp_path / "b.uc").write_text((ROOT / "programs/demo/qout.uc").read_text())
    text = """populations:
  A: {program: a.uc, size: 1}
  B: {program: b.uc, size: 1}
connections:
  - from: A.s
    to: B.q
    type: dense
    weight: 0
    learning:
      rule: ["dt = 2*u0*y1 - u0*t", "dw = 2^-1*x0*1.5"]
"""
    f = tmp_path / "net.yaml"
    f.write_text(text)
    with pytest.raises(DiagnosticError) as e:
        load_network(f)
    d = e.value.diagnostics[0]
    assert d.span.file == str(f) and d.span.line == 10
    line = text.splitlines()[9]
    assert line[d.span.col - 1] == "."        # the caret sits on the bad character


def test_trace_is_clipped_to_trace_bits():
    net = load_network(QWRITE)
    net.injects = []
    sim = Simulation(net, engine="reference")
    sim.inject("Op", "set", 1)
    sim.inject("Op", "dy", [500, -500])
    sim.step()
    np.testing.assert_array_equal(sim.traces("Op")[0, 0], [THI, TLO])
    assert "Op.y1(trace)" in sim.overflows()

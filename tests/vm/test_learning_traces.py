"""Loihi-style learning traces (docs/learning.md, "Traces" and "Epochs") against an
independent oracle written from the documentation: pre-synaptic traces x1, x2 and
spike-driven post traces yK that decay with stochastic rounding and rise by an impulse,
the dependencies x0 / y0 / uK with traces read at the dependency's spike, t_epoch, and
the factors (v + C) and sgn(v + C).  Every engine runs the same networks bit for bit.

The oracle re-implements the documented random source (splitmix64 over the agent seed,
connection, stream, step and neuron) and evaluates each rule as exact fractions; it
shares no code with vm/."""
from __future__ import annotations

import math
import random
from fractions import Fraction

import numpy as np
import pytest

from tests.support.vmbuild import ROOT, P, add_pop, connect, network, obj, program
from vm import Simulation
from vm.rule import parse_rule
from vm.semantics import decay_multiplier
from vm.spec import Inject, Learning, SpikeTrace

M64 = (1 << 64) - 1
TOP = (1 << P.trace_bits) - 1                  # spike traces live in [0, 127]
WLO, WHI = P.weight_range
STREAMS = {"x1": 64, "x2": 65, "y1": 66, "y2": 67, "y3": 68}


# ------------------------------------------------------------------ the oracle
def splitmix(x: int) -> int:
    x = (x + 0x9E3779B97F4A7C15) & M64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & M64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & M64
    return x ^ (x >> 31)


def random_bits(seed, conn, stream, step, post, pre, d):
    h = splitmix(seed & M64)
    for v in (conn, stream, step, post, pre):
        h = splitmix(h ^ v)
    return h >> (64 - d)


def oracle(xs, ys, steps, params, terms, t_epoch, w0, seed, conn=0, rounding="nearest",
           d_bits=0):
    """Weights after every step.  ``xs[s][i]``: pre neuron i's spike arrives at step s;
    ``ys[s][j]``: post neuron j spikes at step s.  ``params[name] = (impulse, tau)``.
    ``terms``: (coefficient, dependency, function(value) -> product of the other
    factors), where value(name, at) reads a variable at a within-epoch time."""
    npre, npost = len(xs[0]), len(ys[0])
    size = {"x": npre, "y": npost}
    trace = {n: [0] * size[n[0]] for n in params}
    hist = {n: [list(trace[n])] + [None] * t_epoch for n in params}
    w = [[w0] * npre for _ in range(npost)]
    tx, ty = [0] * npre, [0] * npost
    out = []
    for s in range(steps):
        now = s % t_epoch + 1
        for n, (imp, tau) in params.items():
            mult = round(4096 * math.exp(-1 / tau)) if tau else 0
            spikes = xs[s] if n[0] == "x" else ys[s]
            for k in range(size[n[0]]):
                u = random_bits(seed, conn, STREAMS[n], s, k, 0, 12)
                v = math.floor(Fraction(trace[n][k] * mult + u, 4096))
                if spikes[k]:
                    v = min(v + imp, TOP)
                trace[n][k] = v
            hist[n][now] = list(trace[n])
        for i in range(npre):
            tx[i] = now if xs[s][i] else tx[i]
        for j in range(npost):
            ty[j] = now if ys[s][j] else ty[j]
        if now == t_epoch:
            epoch = s // t_epoch
            for j in range(npost):
                for i in range(npre):
                    def value(name, dep, j=j, i=i):
                        if name == "x0":
                            return int(tx[i] > 0)
                        if name == "y0":
                            return int(ty[j] > 0)
                        if name[0] == "u":
                            return int(epoch % (1 << int(name[1:])) == 0)
                        if name == "w":
                            return w[j][i]
                        at = tx[i] if dep == "x0" else ty[j] if dep == "y0" else t_epoch
                        return hist[name][at][i if name[0] == "x" else j]
                    total = sum(Fraction(c) * value(dep, dep) * f(lambda n: value(n, dep))
                                for c, dep, f in terms)
                    if rounding == "nearest":
                        delta = math.floor(total + Fraction(1, 2))
                    else:
                        u = random_bits(seed, conn, 0, s, j, i, d_bits)
                        delta = math.floor(total + Fraction(u, 1 << d_bits))
                    w[j][i] = min(max(w[j][i] + delta, WLO), WHI)
            for n in params:
                hist[n][0] = hist[n][t_epoch]
            tx, ty = [0] * npre, [0] * npost
        out.append([row[:] for row in w])
    return np.array(out)


# ------------------------------------------------------------------ the networks
def source():
    """Sends 1 on 'spike' when its 'drive' is non-zero; ignores 'syn'."""
    return obj("src", [("rdin", 0, 0), ("bz", 0, "done"), ("ldi", 1, 1), ("send", 0, 1),
                       "done:", ("end",)],
               regs=[("d", "temp", 0), ("one", "temp", 0)], inputs=["drive", "syn"],
               outputs=["spike"])


def rasters(steps, npre, npost, p, seed):
    rng = random.Random(seed)
    pre = [[rng.random() < p for _ in range(npre)] for _ in range(steps)]
    post = [[rng.random() < p for _ in range(npost)] for _ in range(steps)]
    return pre, post


def stdp_network(pre_raster, post_raster, learning, w0):
    net = network()
    add_pop(net, "pre", source(), len(pre_raster[0]))
    add_pop(net, "post", source(), len(post_raster[0]))
    for pop, raster in (("pre", pre_raster), ("post", post_raster)):
        for s, row in enumerate(raster):
            on = [k for k, v in enumerate(row) if v]
            if on:
                net.injects.append(Inject(s, pop, 0, on, 250))
    connect(net, "pre", "spike", "post", "syn",
            np.full((len(post_raster[0]), len(pre_raster[0])), w0), learning=learning,
            name="plastic")
    return net


def spike_learning(rules, t_epoch=1, rounding="nearest", **params):
    traces = {n: SpikeTrace(i, t, decay_multiplier(t)) for n, (i, t) in params.items()}
    return Learning([parse_rule(r, P) for r in rules], rounding, 0, t_epoch, traces,
                    post_port=0)


def weight_trajectory(net, steps, engine, seed=3):
    sim = Simulation(net, agents=1, seed=seed, engine=engine)
    out, sent = [], []
    for _ in range(steps):
        sim.step()
        out.append(sim.weights("plastic")[0])
        sent.append((sim.sent("pre", "spike")[0].copy(), sim.sent("post", "spike")[0].copy()))
    return np.array(out), sent


def arrivals(raster):
    """Pre spikes are sent in the step of their injection and arrive one step later."""
    return [[False] * len(raster[0])] + raster[:-1]


# ------------------------------------------------------------------ the tests
STDP = "dw = 2^-2*x1*y0 - 2^-2*y1*x0"          # Lava's STDP tutorial rule


def stdp_terms(a=Fraction(1, 4), b=Fraction(-1, 4)):
    return [(a, "y0", lambda v: v("x1")), (b, "x0", lambda v: v("y1"))]


@pytest.mark.parametrize("t_epoch", [1, 2, 4])
def test_stdp_weight_trajectory_matches_the_oracle(engine, t_epoch):
    steps = 200
    pre, post = rasters(steps, 3, 2, 0.08, seed=t_epoch)
    lr = spike_learning([STDP], t_epoch, x1=(16, 10), y1=(16, 10))
    got, sent = weight_trajectory(stdp_network(pre, post, lr, 50), steps, engine)
    # the spikes are the rasters' (one step of delivery for the pre-synaptic ones)
    assert [list(p) for p, _ in sent] == pre and [list(q) for _, q in sent] == post
    want = oracle(arrivals(pre), post, steps, {"x1": (16, 10), "y1": (16, 10)},
                  stdp_terms(), t_epoch, 50, seed=3)
    np.testing.assert_array_equal(got, want)
    assert len({int(v) for v in want.ravel()}) > 5          # the weights really moved


def test_traces_decay_rise_and_saturate(engine):
    # a tau-3 trace with impulse 100 saturates at 127 on close spikes; tau 0 keeps
    # nothing from one step to the next; x2 with tau 40 decays slowly
    steps = 60
    pre, post = rasters(steps, 4, 3, 0.3, seed=9)
    params = {"x1": (100, 3), "x2": (30, 40), "y1": (100, 0), "y2": (7, 5)}
    rules = ["dw = 2^-3*x1*y0 - 2^-4*x2*y0 + 2^-2*y1*x0 - 2^-3*y2*x0"]
    lr = spike_learning(rules, 1, **params)
    got, _ = weight_trajectory(stdp_network(pre, post, lr, 0), steps, engine)
    terms = [(Fraction(1, 8), "y0", lambda v: v("x1")), (Fraction(-1, 16), "y0", lambda v: v("x2")),
             (Fraction(1, 4), "x0", lambda v: v("y1")), (Fraction(-1, 8), "x0", lambda v: v("y2"))]
    np.testing.assert_array_equal(got, oracle(arrivals(pre), post, steps, params, terms, 1, 0,
                                              seed=3))


def test_brackets_signs_decimation_and_stochastic_rounding(engine):
    steps = 80
    pre, post = rasters(steps, 3, 3, 0.2, seed=4)
    params = {"x1": (20, 6), "y1": (20, 6)}
    rules = ["dw = 3*2^-3*(x1 - 5)*y0 - 2^-2*sgn(w - 3)*(y1 + 2)*x0 + u1*2^-3*y0"]
    lr = spike_learning(rules, 2, "stochastic", **params)
    got, _ = weight_trajectory(stdp_network(pre, post, lr, 4), steps, engine)
    sgn = lambda x: (x > 0) - (x < 0)                          # noqa: E731
    terms = [(Fraction(3, 8), "y0", lambda v: v("x1") - 5),
             (Fraction(-1, 4), "x0", lambda v: sgn(v("w") - 3) * (v("y1") + 2)),
             (Fraction(1, 8), "u1", lambda v: v("y0"))]
    want = oracle(arrivals(pre), post, steps, params, terms, 2, 4, seed=3,
                  rounding="stochastic", d_bits=3)
    np.testing.assert_array_equal(got, want)


def full_run(net, steps, engine, agents=3):
    sim = Simulation(net, agents=agents, seed=7, engine=engine)
    snaps = []
    for _ in range(steps):
        sim.step()
        snaps.append(sim.snapshot())
    return snaps


def assert_same_runs(a, b):
    assert len(a) == len(b)
    for step, (x, y) in enumerate(zip(a, b)):
        assert x.keys() == y.keys()
        for k in x:
            np.testing.assert_array_equal(x[k], y[k], err_msg=f"step {step}: {k}")


@pytest.mark.parametrize("rules, t_epoch, rounding", [
    # the tag, the delay and the weight, each reading the ones written before it
    (["dt = 2^-1*x1*y0 - 2^-2*t*u0", "dd = y0*sgn(x1 - 9) + x0*(d - 40)*2^-3",
      "dw = 2^-3*t*x0 + 2^-2*d*y0 - y2*x0*2^-4"], 3, "stochastic"),
    (["dd = 3*y0 - x0", "dw = 2^-2*(d + 1)*x0 - 2^-1*x2*y0"], 1, "nearest"),
    # products beyond int32 (the lanes engine widens them to int64 lanes)
    (["dt = y0*x1", "dw = 2^-20*x1*y0*w*t*(d + 4000) - x0*y2*2^-3"], 2, "stochastic"),
])
def test_tags_delays_and_every_trace_agree_on_every_engine(engine, rules, t_epoch, rounding):
    steps = 40
    pre, post = rasters(steps, 5, 4, 0.25, seed=len(rules))
    lr = spike_learning(rules, t_epoch, rounding, x1=(30, 4), x2=(9, 20), y2=(40, 2))
    lr.delay_init = 20
    net = stdp_network(pre, post, lr, 10)
    a, b = full_run(net, steps, "reference"), full_run(net, steps, engine)
    assert_same_runs(a, b)
    if any(r.startswith("dd") for r in rules):                         # the delays moved
        assert len({int(v) for v in a[-1]["plastic.D"].ravel()}) > 2
    assert len({int(v) for v in a[-1]["plastic.W"].ravel()}) > 2


def test_int64_lanes_agree(monkeypatch):
    from tests.support.engines import unavailable
    if unavailable("lanes"):
        pytest.skip(unavailable("lanes"))
    monkeypatch.setenv("UCC_LANES", "64")
    steps = 30
    pre, post = rasters(steps, 4, 3, 0.3, seed=8)
    lr = spike_learning(["dd = y0*sgn(x1 - 9)", "dw = 2^-3*x1*y0*(d + 2) - 2^-2*y1*x0"], 2,
                        "stochastic", x1=(30, 4), y1=(20, 6))
    net = stdp_network(pre, post, lr, 10)
    assert_same_runs(full_run(net, steps, "reference"), full_run(net, steps, "lanes"))


def test_brackets_and_signs_on_program_traces_agree_on_every_engine(engine):
    # per-step rules on a trace the post program sets: the engines' skipping path
    steps = 30
    pre, post = rasters(steps, 4, 3, 0.3, seed=2)
    # post: its trace y1 is this step's drive (0, or 250 clipped to 63)
    prog = obj("tr", [("rdin", 0, 0), ("trace", 1, 0), ("bz", 0, "done"), ("ldi", 1, 1),
                      ("send", 0, 1), "done:", ("end",)],
               regs=[("d", "temp", 0), ("one", "temp", 0)], inputs=["drive", "syn"],
               outputs=["spike"])
    lr = Learning([parse_rule("dt = u0*sgn(y1 - 30) + 2*x0", P),
                   parse_rule("dw = x0*(t - 3)*2^-1 - u0*sgn(w + 4)", P)], "nearest", 2)
    assert lr.plain
    net = stdp_network(pre, post, lr, 0)
    net.populations["post"].program = program(prog)
    a, b = full_run(net, steps, "reference"), full_run(net, steps, engine)
    assert_same_runs(a, b)
    assert len({int(v) for v in a[-1]["plastic.W"].ravel()}) > 2


# ------------------------------------------------------------------ net.yaml
SRC = """neuron src
in drive: -1000..1000
in syn: -1000..1000
out spike
if drive != 0 {
    send(spike, 1)
}
end
"""


def load(tmp_path, learning: str, extra_out: str = ""):
    from vm import load_network
    src = SRC if not extra_out else SRC.replace("out spike", f"out spike\nout {extra_out}")
    (tmp_path / "src.uc").write_text(src)
    (tmp_path / "net.yaml").write_text(f"""populations:
  pre: {{program: src.uc, size: 2}}
  post: {{program: src.uc, size: 2}}
connections:
  - from: pre.spike
    to: post.syn
    type: dense
    weight: 50
    name: plastic
    learning:
{learning}""")
    return load_network(tmp_path / "net.yaml")


def test_lava_keys_load_into_the_learning(tmp_path):
    net = load(tmp_path, """      rule: "dw = 2^-2*x1*y0 - 2^-2*y1*x0"
      x1_impulse: 16
      x1_tau: 10
      y1_impulse: 16
      y1_tau: 10
      t_epoch: 4
""")
    lr = net.connection("plastic").learning
    assert lr.t_epoch == 4 and lr.post_port == 0 and not lr.plain
    assert lr.spike_traces["x1"] == SpikeTrace(16, 10, round(4096 * math.exp(-0.1)))
    assert lr.trace_kind("y1") == "spike" and lr.trace_kind("y2") == "program"


@pytest.mark.parametrize("learning, code, words", [
    ('      rule: "dw = x1*y0"\n', "E1403", "x1_impulse"),
    ('      rule: "dw = x0*y2"\n      y2_impulse: 200\n', "E1107", "y2_impulse: 200 is outside [0, 127]"),
    ('      rule: "dw = x0*y1"\n      y1_tau: -1\n', "E1107", "[0, 4095]"),
    ('      rule: "dw = x0"\n      t_epoch: 64\n', "E1107", "[1, 63]"),
    ('      rule: ["dt = u1*y1", "dw = u2*x0*t"]\n', "E1404", "u1 and u2"),
    ('      rule: "dw = y0*x0"\n      bap: spkie\n', "E1403", "did you mean 'spike'"),
])
def test_bad_learning_parameters_are_diagnostics(tmp_path, learning, code, words):
    from ucc.diag import DiagnosticError
    with pytest.raises(DiagnosticError) as e:
        load(tmp_path, learning)
    d = e.value.diagnostics[0]
    text = d.message + " ".join(d.notes)
    assert d.code == code and words in text, (d.code, text)
    assert d.span.file.endswith("net.yaml") and d.span.line >= 9


def test_y0_needs_one_post_port_or_bap(tmp_path):
    from ucc.diag import DiagnosticError
    with pytest.raises(DiagnosticError) as e:
        load(tmp_path, '      rule: "dw = y0*x0"\n', extra_out="other")
    assert e.value.diagnostics[0].code == "E1403"
    assert "bap" in " ".join(e.value.diagnostics[0].notes)
    net = load(tmp_path, '      rule: "dw = y0*x0"\n      bap: other\n', extra_out="other")
    assert net.connection("plastic").learning.post_port == 1


# ------------------------------------------------------------------ Lava's STDP tutorial
LAVA_STDP = ROOT / "programs" / "lava_stdp.yaml"
# tutorial08_stdp.ipynb's STDPLoihi(learning_rate=1, A_plus=1, A_minus=-1, tau_plus=10,
# tau_minus=10, t_epoch=4): the rule string Lava's float_to_literal writes
TUTORIAL_08 = ('"dw = 1 * (-2) * x0 * y1 +1 * 2 * y0 * x1"',
               '"dw = (1) * (-1) * x0 * y1 +(1) * (1) * y0 * x1"'), ("t_epoch: 2", "t_epoch: 4")


def _lava_run(path, engine):
    from vm import load_network
    net = load_network(path)
    steps = net.steps
    pre = [[False] for _ in range(steps)]
    post = [[False] for _ in range(steps)]
    for inj in net.injects:
        (pre if inj.pop == "lif_pre" else post)[inj.step][0] = True
    sim = Simulation(net, agents=1, seed=0, engine=engine)
    got, spikes = [], []
    for _ in range(steps):
        sim.step()
        got.append(sim.weights("plastic_dense")[0])
        spikes.append((bool(sim.sent("lif_pre", "s_out")[0, 0]),
                       bool(sim.sent("lif_post", "s_out")[0, 0])))
    return net, pre, post, np.array(got), spikes


@pytest.mark.parametrize("tutorial", ["09", "08"])
def test_lavas_stdp_tutorial_network_matches_the_oracle(engine, tutorial, tmp_path):
    path = LAVA_STDP
    if tutorial == "08":
        text = LAVA_STDP.read_text()
        for old, new in TUTORIAL_08:
            assert old in text
            text = text.replace(old, new)
        path = tmp_path / "lava_stdp_08.yaml"
        path.write_text(text)
    net, pre, post, got, spikes = _lava_run(path, engine)
    # the LIFs fire exactly at their patterns' steps (250 << 6 crosses vth << 6 = 15360,
    # the learning connection's at most 127 << 6 never does)
    assert [p for p, _ in spikes] == [r[0] for r in pre]
    assert [q for _, q in spikes] == [r[0] for r in post]
    lr = net.connection("plastic_dense").learning
    a, b = (-2, 2) if tutorial == "09" else (-1, 1)
    terms = [(b, "y0", lambda v: v("x1")), (a, "x0", lambda v: v("y1"))]
    want = oracle(arrivals(pre), post, net.steps, {"x1": (16, 10), "y1": (16, 10)}, terms,
                  lr.t_epoch, 50, seed=0, conn=0)
    np.testing.assert_array_equal(got[:, 0, 0], want[:, 0, 0])
    assert len(set(want[:, 0, 0].tolist())) >= 4            # potentiated and depressed


def test_probes_record_the_kept_traces_and_delays(engine):
    # x1@1 is the trace after every step; y1, d, on every engine as on the reference
    steps = 24
    pre, post = rasters(steps, 3, 2, 0.3, seed=5)
    lr = spike_learning(["dd = y0 - x0", "dw = 2^-2*x1*y0 - 2^-2*y1*x0"], 3, x1=(20, 5),
                        y1=(30, 8))
    net = stdp_network(pre, post, lr, 10)
    keys = ["plastic.x1", "plastic.y1@2", "plastic.d@3"]
    got = {}
    for eng in ("reference", engine):
        sim = Simulation(net, agents=2, seed=1, engine=eng, probes=keys)
        sim.run(steps)
        got[eng] = sim.connection_probe_arrays()
    ref = Simulation(net, agents=2, seed=1, engine="reference")
    x1 = []
    for _ in range(steps):
        ref.step()
        x1.append(ref.connection_var("plastic", "x1"))
    for k in got["reference"]:
        np.testing.assert_array_equal(got["reference"][k][1], got[engine][k][1], err_msg=k)
    np.testing.assert_array_equal(got[engine]["plastic.x1"][1], np.array(x1))
    assert got[engine]["plastic.x1"][1].max() > 20        # it rose and decayed
    assert got[engine]["plastic.d@3"][1].shape == (8, 2, 2, 3)

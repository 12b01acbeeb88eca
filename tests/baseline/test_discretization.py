"""The named discretizations (ucc.discretization): the float definition, its fixed-point
form, the VM's input layer generated from it, and the policy files that name it."""
import json
import math

import numpy as np
import pytest
import yaml

from tests.support.harness import PROGRAMS, Neuron
from ucc import discretization as D
from ucc.baseline.evaluate import evaluate
from ucc.baseline.qlearn import DEFAULT_THETA_DOT_EDGES, DEFAULT_THETA_EDGES, Config, train
from ucc.policyfile import Policy, PolicyError, read, validate, write

S = D.SCALE


def source_bucket(v, lo, hi, n):
    """The cited source's bucketing, written out as it is there (Muetsch 2020)."""
    scaling = (v + abs(lo)) / (hi - lo)
    b = int(round((n - 1) * scaling))
    return min(n - 1, max(0, b))


def test_paper_is_the_sources_bucketing():
    th = np.float32(2 * 12 * 2 * math.pi / 360)           # gym's observation_space.high[2]
    assert D.PAPER.theta.hi == float(th) == -D.PAPER.theta.lo
    assert D.PAPER.theta_dot.hi == math.radians(50)
    rng = np.random.default_rng(5)
    for ax in D.PAPER.axes:
        vals = np.concatenate([rng.uniform(-1.2 * ax.hi, 1.2 * ax.hi, 3000),
                               np.array(ax.edges), np.nextafter(ax.edges, 9),
                               np.nextafter(ax.edges, -9), [0.0, ax.lo, ax.hi]])
        for v in vals:
            assert ax.bin(float(v)) == source_bucket(float(v), ax.lo, ax.hi, ax.n)


def test_paper_ties_go_to_the_even_bin():
    # exactly representable ties: 0 is the middle edge of both features
    assert D.PAPER.theta.bin(0.0) == 2                    # round(2.5) = 2
    assert D.PAPER.theta_dot.bin(0.0) == 6                # round(5.5) = 6
    # a tie k + 1/2 of the formula for every k: the even one of k, k + 1
    for ax in D.PAPER.axes:
        for k in range(ax.n - 1):
            v = ax.lo + (k + 0.5) * (ax.hi - ax.lo) / (ax.n - 1)
            t = (ax.n - 1) * ((v - ax.lo) / (ax.hi - ax.lo))
            if t == k + 0.5:                              # the float value is the tie
                assert ax.bin(v) == (k if k % 2 == 0 else k + 1)
    # only the four middle theta bins are reachable before the failure angle
    assert {D.PAPER.theta.bin(v) for v in np.linspace(-0.2095, 0.2095, 2001)} == {1, 2, 3, 4}


def test_tuned_is_todays_digitize():
    assert list(D.TUNED.theta.edges) == DEFAULT_THETA_EDGES
    assert list(D.TUNED.theta_dot.edges) == DEFAULT_THETA_DOT_EDGES
    rng = np.random.default_rng(1)
    for ax in D.TUNED.axes:
        e = np.array(ax.edges)
        for v in np.concatenate([rng.uniform(-1, 1, 2000), e, np.nextafter(e, 9),
                                 np.nextafter(e, -9)]):
            assert ax.bin(float(v)) == int(np.digitize(v, e, right=False))


def _near_edges(ax):
    out = set()
    for t in ax.thresholds():
        out.update(range(t - 3, t + 4))
    return sorted(out)


@pytest.mark.parametrize("disc", D.NAMES)
def test_fixed_point_thresholds(disc):
    d = D.get(disc)
    for ax in d.axes:
        T = ax.thresholds()
        assert T == sorted(T) and len(set(T)) == len(T) == ax.n - 1
        for e, t in zip(ax.edges, T):
            assert abs(e * S - t) <= 1                    # at most one Q12 step from the edge
        xs = _near_edges(ax) + list(range(-3 * S, 3 * S + 1, 7))
        for x in xs:
            vm = ax.bin_fixed(x)
            if disc == "paper":       # the VM's bin of its x is the float bin of x / 4096
                assert vm == ax.bin(x / S), (x, vm)
            else:                     # digitize over the Q12-rounded edges
                assert vm == int(np.digitize(x / S, np.array(T) / S, right=False))
                assert abs(vm - ax.bin(x / S)) <= 1


def test_paper_thresholds_fold_the_tie_rule():
    # theta 0 is a tie that goes to the lower bin 2: the VM needs x >= 1 for bin 3;
    # theta_dot 0 goes to the upper bin 6: x >= 0 is bin 6
    assert D.PAPER.theta.thresholds() == [-1372, -686, 1, 687, 1373]
    assert D.PAPER.theta_dot.thresholds() == [-3249, -2599, -1949, -1299, -649, 0,
                                              650, 1300, 1950, 2600, 3250]
    assert D.TUNED.theta.thresholds() == [-572, -286, 0, 286, 572]


def _ip_params(name):
    spec = yaml.safe_load((PROGRAMS / name).read_text())
    return spec["populations"]["Ip"]["params"], spec["policy"]["discretization"]


@pytest.mark.parametrize("name,disc", [("qlearn.yaml", "paper"),
                                       ("qlearn-infer.yaml", "paper"),
                                       ("qlearn-tuned.yaml", "tuned"),
                                       ("qlearn-tuned-infer.yaml", "tuned")])
def test_vm_input_layer_is_the_discretization(name, disc):
    """The generated input layer in the VM against the definition, on values on, just
    below and just above every threshold of both features."""
    spec, named = _ip_params(name)
    assert named == disc
    d = D.get(disc)
    th = [x for t in d.theta.thresholds() for x in (t - 1, t, t + 1)] + [-5000, 5000]
    om = [x for t in d.theta_dot.thresholds() for x in (t - 1, t, t + 1)] + [-9000, 9000]
    pairs = [(a, b) for a in th for b in om[:12]] + [(a, b) for a in th[:6] for b in om]
    nrn = Neuron("input.uc", size=72, params={k: str(v) for k, v in spec.items()},
                 agents=len(pairs))
    t = np.array([[p[0]] * 72 for p in pairs])
    w = np.array([[p[1]] * 72 for p in pairs])
    s = nrn.step(gate=1, theta=t, omega=w)["s?"]
    assert (s.sum(axis=1) == 1).all()
    got = s.argmax(axis=1)
    for (a, b), g in zip(pairs, got):
        want = d.theta.bin_fixed(a) * 12 + d.theta_dot.bin_fixed(b)
        assert g == want, (a, b)
        if disc == "paper":
            assert g == d.state(a / S, b / S)


def test_policy_files_name_their_discretization(tmp_path):
    q = [[0] * 72, [1] * 72]
    p = Policy(edges=D.PAPER.edges, q=q, discretization="paper")
    write(tmp_path / "p.json", p)
    back = read(tmp_path / "p.json")
    assert back.discretization == "paper" and "discretization" not in back.meta
    old = {"format": "ucc-policy/1", "features": ["theta", "theta_dot"],
           "edges": D.TUNED.edges, "q": q}
    assert validate(old).discretization == "tuned"         # files before the field
    with pytest.raises(PolicyError, match="discretization"):
        validate({**old, "discretization": 3})
    with pytest.raises(PolicyError, match="unknown discretization"):
        evaluate(validate({**old, "discretization": "blog"}), trials=1)
    with pytest.raises(PolicyError, match="not the 'paper'"):
        evaluate(validate({**old, "discretization": "paper"}), trials=1)


def test_evaluate_bins_with_the_policys_discretization():
    # push right when the theta_dot bin is >= 7, else left: theta_dot > 0.159 under
    # paper, >= 0.1 under tuned; the same table plays differently
    q = [[0 if s % 12 >= 7 else 1 for s in range(72)],
         [1 if s % 12 >= 7 else 0 for s in range(72)]]
    a = evaluate(Policy(edges=D.PAPER.edges, q=q, discretization="paper"), trials=10)
    b = evaluate(Policy(edges=D.TUNED.edges, q=q, discretization="tuned"), trials=10)
    assert a.scores != b.scores


def test_cpu_baseline_trains_with_either(tmp_path):
    r = train(Config(updates=3000, discretization="paper"), 0)
    pol = r.policy()
    assert pol.discretization == "paper" and pol.edges == D.PAPER.edges
    assert r.config.bins() is D.PAPER
    # unreachable theta bins (0 and 5) are never visited: they keep Q = -127
    for s in range(72):
        if s // 12 in (0, 5):
            assert pol.q[0][s] == pol.q[1][s] == -127.0
    t = train(Config(updates=3000), 0).policy()
    assert t.discretization == "tuned" and t.edges == D.TUNED.edges
    with pytest.raises(ValueError, match="fixed edges"):
        Config(discretization="paper", theta_edges=[-1, -.5, 0, .5, 1]).bins()
    write(tmp_path / "p.json", pol)
    assert json.loads((tmp_path / "p.json").read_text())["discretization"] == "paper"


def test_a_config_trains_with_its_discretizations_edges():
    """Config(discretization=NAME) without edges of its own bins with NAME's edges, for
    every named discretization (narrow's differ from the tuned defaults)."""
    from ucc.baseline.qlearn import Config
    for name in D.NAMES:
        assert Config(discretization=name).bins().edges == D.get(name).edges, name

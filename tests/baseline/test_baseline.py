"""The CPU Q-learning baseline: schedule, discretisation, switches, policy files, eval."""
from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

from ucc import policyfile as pol
from ucc.baseline.evaluate import evaluate
from ucc.baseline.qlearn import (DEFAULT_THETA_DOT_EDGES, DEFAULT_THETA_EDGES, Config,
                                 rate, state_index, train)


def test_rate_schedule():
    assert rate(0) == 1.0 and rate(24) == 1.0
    assert rate(249) == pytest.approx(0.1) and rate(400) == 0.1
    assert rate(99) == pytest.approx(1 - math.log10(4))
    r = [rate(k) for k in range(600)]
    assert all(a >= b for a, b in zip(r, r[1:]))


def test_state_index_is_numpy_digitize():
    rng = np.random.default_rng(0)
    e1, e2 = DEFAULT_THETA_EDGES, DEFAULT_THETA_DOT_EDGES
    assert len(e1) == 5 and len(e2) == 11
    vals = list(rng.uniform(-0.3, 0.3, 300)) + list(e1)
    for th, thd in zip(vals, list(rng.uniform(-3, 3, 300)) + list(e2[:5])):
        want = int(np.digitize(th, e1)) * 12 + int(np.digitize(thd, e2))
        assert state_index(th, thd, e1, e2) == want
    assert state_index(-1, -9, e1, e2) == 0 and state_index(1, 9, e1, e2) == 71


def test_train_is_deterministic_and_counts_updates():
    c = Config(updates=3000)
    a, b = train(c, 5), train(c, 5)
    assert a.q == b.q and a.updates == b.updates == 3000 and not a.early_stop
    assert train(c, 6).q != a.q


@pytest.mark.parametrize("switches", [{"clamp": True}, {"int_round": "nearest", "clamp": True},
                                      {"lcg": True, "fixed_cartpole": True,
                                       "int_round": "floor", "clamp": True}])
def test_switches_bound_and_type(switches):
    r = train(Config(updates=4000, **switches), 1)
    flat = r.q[0] + r.q[1]
    assert all(-127 <= v <= 126 for v in flat)
    if "int_round" in switches:
        assert all(isinstance(v, int) for v in flat)
    for s in range(72):       # the tie fix: never both at the top
        assert not (r.q[0][s] == r.q[1][s] == 126)


def test_unclamped_float_exceeds_chip_range():
    # rewards +8 and gamma 0.99 make the float fixed point 800: without the clamp Q
    # leaves [-127, 126] -- the clamp switch must be what keeps it inside
    r = train(Config(updates=30000), 0)
    assert max(r.q[0] + r.q[1]) > 126


def test_stochastic_rounding_is_seeded_and_climbs_out_of_the_dead_zone():
    """int_round="stochastic": U rounds up with the probability of its fraction, from a
    generator seeded by the agent's seed.  With a reward of 1 a safe step's update is
    below 1/2 while Q is near its start, so nearest rounding leaves far more of the
    table at its start than stochastic rounding does."""
    kw = dict(updates=20_000, reward=1, q_init=0, clamp=True, fixed_cartpole=True, lcg=True)
    near = train(Config(int_round="nearest", **kw), 4)
    stoch = train(Config(int_round="stochastic", **kw), 4)
    assert stoch.q == train(Config(int_round="stochastic", **kw), 4).q
    moved = [sum(v != 0 for v in r.q[0] + r.q[1]) for r in (near, stoch)]
    assert moved[1] > moved[0], moved
    assert max(stoch.q[0] + stoch.q[1]) > max(near.q[0] + near.q[1])


def test_floor_rounding_differs_from_nearest():
    a = train(Config(updates=5000, int_round="floor"), 2)
    b = train(Config(updates=5000, int_round="nearest"), 2)
    assert a.q != b.q


def test_early_stop_at_500():
    # a short run that reaches a score of 500 stops early
    for seed in range(40):
        r = train(Config(updates=50_000), seed)
        if r.early_stop:
            assert r.best_score == 500 and r.updates < 50_000
            return
    pytest.fail("no early stop in 40 seeds")


def test_without_the_early_stop_the_budget_is_spent():
    for seed in range(40):
        r = train(Config(updates=30_000), seed)
        if r.early_stop:
            full = train(Config(updates=30_000, early_stop=False), seed)
            assert not full.early_stop and full.updates == 30_000
            assert full.best_score >= 500
            return
    pytest.fail("no early stop in 40 seeds")


def test_epsilon_from_the_last_episode(monkeypatch):
    """epsilon = alpha is rate(the last finished episode's score): within an episode
    every step reads one score, the first episode's is 0 (rate 1), and each later one
    reads the score its predecessor ended with."""
    import ucc.baseline.qlearn as Q
    reads = []

    class Spy(list):
        def __getitem__(self, k):
            reads.append(k)
            return list.__getitem__(self, k)

    real = Q.rate_table
    monkeypatch.setattr(Q, "rate_table", lambda cfg: Spy(real(cfg)))
    run = Q.train(Config(updates=3000, epsilon_score="last"), 5)
    runs = [k for i, k in enumerate(reads) if i == 0 or k != reads[i - 1]]
    assert runs[0] == 0 and len(runs) > 10 and len(set(runs)) > 5
    assert run.episodes >= len(runs)                 # one score per episode at most
    reads.clear()
    Q.train(Config(updates=3000), 5)                 # running: a new score every step
    changes = sum(a != b for a, b in zip(reads, reads[1:]))
    assert changes > 5 * len(runs)
    monkeypatch.undo()
    assert run.q != Q.train(Config(updates=3000), 5).q


def test_chip_resets_are_the_circuits_q12_draws():
    from ucc.baseline.qlearn import _FloatEnv
    from ucc.fixedpoint.lcg import LCG
    env = _FloatEnv(3, LCG(12345), chip_resets=True)
    seen = set()
    for _ in range(300):
        env.reset()
        for v in env.env.state:
            k = v * 4096
            assert k == int(k) and -204 <= k <= 204
            seen.add(int(k))
    assert min(seen) < -190 and max(seen) > 190
    r = train(Config(updates=2000, resets="chip"), 1)
    assert r.q != train(Config(updates=2000), 1).q
    with pytest.raises(ValueError, match="resets"):
        Config(resets="numpy")
    with pytest.raises(ValueError, match="epsilon_score"):
        Config(epsilon_score="first")


# ---------------------------------------------------------------- policy files
def _policy(q=None):
    q = q or [[0] * 72, [0] * 72]
    return pol.Policy(edges=[list(DEFAULT_THETA_EDGES), list(DEFAULT_THETA_DOT_EDGES)], q=q,
                      meta={"platform": "test", "seed": 1})


def test_policy_round_trip(tmp_path):
    p = tmp_path / "p.json"
    r = train(Config(updates=2000, int_round="nearest", clamp=True), 3)
    pol.write(p, r.policy())
    d = json.loads(p.read_text())
    assert d["format"] == "ucc-policy/1" and d["features"] == ["theta", "theta_dot"]
    assert len(d["q"]) == 2 and all(len(row) == 72 for row in d["q"])
    assert all(isinstance(v, int) for v in d["q"][0])
    assert d["switches"]["int_round"] == "nearest" and d["updates"] == 2000
    back = pol.read(p)
    assert back.q == r.q and back.edges[1] == list(DEFAULT_THETA_DOT_EDGES)
    assert [f for f in os.listdir(tmp_path) if f.startswith(".tmp")] == []


@pytest.mark.parametrize("mutate,msg", [
    (lambda d: d.update(format="ucc-policy/2"), "format"),
    (lambda d: d["edges"][0].pop(), "edges[0]"),
    (lambda d: d["edges"][1].reverse(), "strictly increasing"),
    (lambda d: d["q"][1].append(0), "q[1]"),
    (lambda d: d["q"][0].__setitem__(3, "x"), "q[0][3]"),
    (lambda d: d["q"][0].__setitem__(3, float("nan")), "q[0][3]"),
    (lambda d: d.update(features=["x", "theta"]), "features"),
])
def test_policy_validation_errors(mutate, msg):
    d = _policy().to_json()
    mutate(d)
    with pytest.raises(pol.PolicyError, match=msg.replace("[", r"\[").replace("]", r"\]")):
        pol.validate(d)


def test_policy_read_errors(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text("{\n  \"format\": ,\n}")
    with pytest.raises(pol.PolicyError, match=r"bad.json:2:\d+: not valid JSON"):
        pol.read(p)
    with pytest.raises(pol.PolicyError, match="no such file"):
        pol.read(tmp_path / "missing.json")


# ---------------------------------------------------------------- evaluation
def test_evaluate_hand_policy_and_random():
    # push towards where the pole is falling: right if theta_dot > 0
    q = [[0] * 72, [0] * 72]
    for s in range(72):
        b_th, b_thd = divmod(s, 12)
        if b_thd >= 6:
            q[1][s] = 1
        else:
            q[0][s] = 1
    good = evaluate(_policy(q), trials=20, seed=0)
    assert good.mean > 150
    rnd = evaluate(_policy(), trials=20, seed=0)         # all ties: random play
    assert rnd.mean < 50 and not rnd.solved
    assert evaluate(_policy(), trials=20, seed=0).scores == rnd.scores
    assert max(good.scores) <= 200                       # CartPole-v0's TimeLimit


def test_evaluation_ties_left_always_pushes_left():
    """ties="left": an all-equal table plays action 0 every step (numpy.argmax's choice),
    so every trial is the episode of always pushing left from its start state."""
    import gymnasium as gym
    from ucc.baseline.evaluate import evaluate
    policy = pol.Policy(edges=[list(DEFAULT_THETA_EDGES), list(DEFAULT_THETA_DOT_EDGES)],
                        q=[[0] * 72, [0] * 72], meta={"platform": "test", "seed": 1})
    ev = evaluate(policy, trials=5, seed=11, ties="left")
    env = gym.make("CartPole-v0")
    want = []
    env.reset(seed=11)
    for t in range(5):
        if t:
            env.reset()
        n, done = 0, False
        while not done:
            _, _, term, trunc, _ = env.step(0)
            n, done = n + 1, term or trunc
        want.append(n)
    assert ev.scores == want
    assert evaluate(policy, trials=5, seed=11).scores != want     # a coin differs
    with pytest.raises(ValueError, match="ties"):
        evaluate(policy, trials=1, ties="right")

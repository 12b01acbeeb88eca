"""Each neuron program of the Q-learning circuit against the paper's formula.

The expected values are computed here from the paper's equations in floating point
(with the rounding allowance the fixed-point program is entitled to) or from plain
Python integers, never by running the ISA's semantics functions.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from tests.support.harness import Neuron

RNG = np.random.default_rng(2024)


def row(values):
    return np.asarray(values, dtype=np.int64).reshape(1, -1)


def test_td_target():
    n = 2000
    q0, q1 = RNG.integers(-127, 127, n), RNG.integers(-127, 127, n)
    r = RNG.choice([8, -8, 0], n)
    nrn = Neuron("td_target.uc", size=n)
    out = nrn.step(gate=1, q0=row(q0), q1=row(q1), reward=row(r))
    sent, got = out["target?"][0], out["target"][0]
    assert np.array_equal(sent, r != 0)                 # silent without a reward
    exact = r + 0.99 * np.maximum(q0, q1)
    pos = r > 0
    assert np.all(np.abs(got[pos] - exact[pos]) <= 0.5 + 1e-9 + 0.01 * 127 / 4096 * 4)
    assert np.array_equal(got[r < 0], r[r < 0])         # only r after a failure
    assert not nrn.step(gate=0, q0=row(q0), q1=row(q1), reward=row(r))["target?"].any()


def test_update_is_alpha_times_error_over_8_rounded_to_nearest():
    n = 3000
    alpha = RNG.integers(0, 4097, n)
    target = RNG.integers(-135, 134, n)
    qold = RNG.integers(-127, 127, n)
    action = RNG.choice([-1, 1], n)
    me = RNG.choice([-1, 1], n)
    nrn = Neuron("update.uc", size=n, params={"me": list(map(int, me))})
    got = nrn.step(gate=1, alpha=row(alpha), target=row(target), qold=row(qold),
                   action=row(action))["du"][0]
    exact = alpha / 4096 * (target - qold) / 8
    want = np.where(action == me, np.floor(exact + 0.5), 0)   # nearest, ties up
    assert np.array_equal(got, want.astype(np.int64))
    # with floor rounding small negative errors would never vanish: nearest has no bias
    small = (action == me) & (np.abs(exact) < 0.5)
    assert np.all(got[small] == 0)


def test_stochastic_update_rounds_up_with_the_probability_of_its_fraction():
    """update_stochastic.uc (qlearn-plus.yaml): U is floor or ceil of alpha * TD / 8,
    ceil with the probability of the fraction, so its mean is alpha * TD / 8 however
    small (nearest rounding's dead zone |U| < 1/2 moves nothing)."""
    n, steps = 400, 50
    rng = np.random.default_rng(16)
    alpha = np.full(n, 410)                          # 0.1 in Q12
    target = rng.integers(-19, 20, n)                # |TD| <= 38: |U| < 1/2
    qold = rng.integers(-19, 20, n)
    nrn = Neuron("update_stochastic.uc", size=n, params={"me": [1] * n},
                 init={"seed": '"(i * 2654435761 + 7) % 8388607 + 1"'})
    exact = alpha * (target - qold) / 2 ** 15
    total = np.zeros(n)
    for _ in range(steps):
        got = nrn.step(gate=1, alpha=row(alpha), target=row(target), qold=row(qold),
                       action=1)["du"][0]
        assert np.all((got == np.floor(exact)) | (got == np.ceil(exact)))
        total += got
    # the mean over agents and steps of U - exact: unbiased within 4 standard errors
    err = (total / steps - exact)
    assert abs(err.mean()) < 4 * 0.5 / np.sqrt(n * steps)
    assert np.any(total != 0) and np.all(np.abs(exact) < 0.5)   # all in the dead zone
    idle = nrn.step(gate=1, alpha=row(alpha), target=row(target), qold=row(qold),
                    action=-1)["du"][0]
    assert not idle.any()                            # the other action's neuron: 0


def _trace_oracle(v0, v1, qold, me):
    n0 = min(max(v0, -127), 126)
    n1 = min(max(v1, -127), 126)
    mine, mine_v = (n0, v0) if me < 0 else (n1, v1)
    if n0 == 126 and n1 == 126:
        mine = 126 if mine_v != qold else 125
    return mine - qold


def test_weight_trace_clamp_and_tie_fix():
    cases = []
    for _ in range(3000):
        q = RNG.integers(-127, 127, 2)
        u = RNG.integers(-40, 41, 2) * (RNG.random(2) < 0.7)
        cases.append((int(q[0] + u[0]), int(q[1] + u[1]), int(q[0]), int(q[1])))
    cases += [(126, 127, 126, 125), (126, 126, 125, 126), (130, 126, 126, 125),
              (-200, 5, -127, 5), (126, 200, 126, 120)]
    n = len(cases)
    v0, v1, q0, q1 = (np.array(c) for c in zip(*cases))
    for me in (-1, 1):
        nrn = Neuron("weight_trace.uc", size=n, params={"me": me})
        qold = q0 if me < 0 else q1
        got = nrn.step(gate=1, v0=row(v0), v1=row(v1), qold=row(qold))["y"][0]
        want = [_trace_oracle(a, b, q, me) for a, b, q in zip(v0, v1, qold)]
        assert got.tolist() == want
    # the tie case of the paper: the updated action keeps 126, the other drops to 125
    nrn = Neuron("weight_trace.uc", size=2, params={"me": "[-1, 1]"})
    y = nrn.step(gate=1, v0=126, v1=row([126, 126]), qold=row([126, 125]))["y"][0]
    # neuron 0 (left) was not updated (v0 == q0), neuron 1 was (v1 = 126 != 125)
    assert y.tolist() == [125 - 126, 126 - 125]


def _eps(score):
    return max(0.1, min(1.0, 1.0 - math.log10((score + 1) / 25)))


def test_rate_calculator_schedule_and_halt():
    nrn = Neuron("rate.uc")
    score = 0
    worst = 0.0
    for t in range(560):
        r = -1 if t == 300 else 1
        out = nrn.step(gate=1, reward=r)
        score_used = score + 1 if r > 0 else score
        eps = out["eps"][0, 0] / 4096
        worst = max(worst, abs(eps - _eps(score_used)))
        assert out["alpha"][0, 0] == out["eps"][0, 0]
        score = 0 if r < 0 else score + 1
        assert out["halt?"][0, 0] == (score >= 500), t
        assert nrn.reg("score")[0, 0] == score
    assert worst < 1.5e-3                                # measured: 4.6e-4
    assert not nrn.step(gate=1, reward=0)["eps?"].any()  # no reward: no rates
    assert not nrn.step(gate=0, reward=1)["eps?"].any()


def test_rate_calculator_from_the_last_episode_and_without_a_stop():
    """from_last = 1: epsilon from the last finished episode's score (0 before the first
    failure, set at each failure); early_stop = 0: no halt however long an episode."""
    nrn = Neuron("rate.uc", params={"from_last": 1, "early_stop": 0})
    score, last = 0, 0
    worst = 0.0
    for t in range(1300):
        r = -1 if t in (40, 90, 700) else 1
        out = nrn.step(gate=1, reward=r)
        if r < 0:
            last = score
        score = 0 if r < 0 else min(score + 1, 1000)
        worst = max(worst, abs(out["eps"][0, 0] / 4096 - _eps(last)))
        assert out["alpha"][0, 0] == out["eps"][0, 0]
        assert not out["halt?"].any(), t
        assert nrn.reg("last")[0, 0] == last and nrn.reg("score")[0, 0] == score
    assert worst < 1.5e-3 and score == 599 and last == 609


# the paper's LCG and the xorshift of qlearn-xorshift.yaml (whose state must not be 0)
GENERATORS = {"": '"(seed * 7919 + i * 104729) % 8388608"',
              "_xorshift": '"(seed * 7919 + i * 104729) % 8388607 + 1"'}


@pytest.mark.parametrize("rng", GENERATORS)
@pytest.mark.parametrize("eps", [0, 410, 2048, 4096])
def test_random_action_explores_with_probability_epsilon(eps, rng):
    agents, n = 50, 40
    nrn = Neuron(f"random_action{rng}.uc", size=n, agents=agents,
                 init={"seed": GENERATORS[rng]})
    explored = left = total = 0
    for _ in range(10):
        out = nrn.step(gate=1, eps=eps)
        explored += out["action?"].sum()
        left += (out["action"] == -1).sum()
        total += agents * n
    rate = explored / total
    assert abs(rate - eps / 4096) < 0.03, rate
    if explored > 200:
        assert abs(left / explored - 0.5) < 0.06


@pytest.mark.parametrize("rng", GENERATORS)
def test_action_select_override_greedy_and_random_ties(rng):
    n = 4000
    qd = RNG.integers(-20, 21, n)
    ov = RNG.choice([-1, 0, 1], n)
    nrn = Neuron(f"action_select{rng}.uc", size=n,
                 init={"seed": '"(i * 2654435761 + 1) % 8388607 + 1"'})
    a = nrn.step(gate=1, qdiff=row(qd), override=row(ov))["action"][0]
    assert np.all(a[ov != 0] == ov[ov != 0])
    greedy = (ov == 0) & (qd != 0)
    assert np.all(a[greedy] == np.sign(qd[greedy]))
    ties = (ov == 0) & (qd == 0)
    assert set(np.unique(a[ties])) == {-1, 1}
    assert abs((a[ties] == 1).mean() - 0.5) < 0.1


def test_input_layer_is_one_hot_digitize():
    import yaml
    from pathlib import Path
    spec = yaml.safe_load((Path(__file__).resolve().parents[2] / "programs/qlearn.yaml")
                          .read_text())["populations"]["Ip"]["params"]
    nrn = Neuron("input.uc", size=72, params={k: str(v) for k, v in spec.items()})
    th_edges = sorted(set(spec["th_lo"]) - {-(1 << 23)})
    om_edges = sorted(set(spec["om_lo"]) - {-(1 << 23)})
    for _ in range(300):
        th, om = int(RNG.integers(-1000, 1000)), int(RNG.integers(-3000, 3000))
        s = nrn.step(gate=1, theta=th, omega=om)["s?"][0]
        assert s.sum() == 1
        assert int(np.argmax(s)) == np.digitize(th, th_edges) * 12 + np.digitize(om, om_edges)
    assert nrn.step(gate=0, theta=0, omega=0)["s?"].sum() == 0


def test_output_layer_relays_q_and_holds_the_trace():
    nrn = Neuron("output.uc", size=2)
    out = nrn.step(g_emit=1, q=row([-50, 17]))
    assert out["qout"][0].tolist() == [-50, 17]
    nrn.step(g_trace=1, y=row([5, -3]))
    assert nrn.sim.traces("P")[0, 0].tolist() == [5, -3]
    nrn.step()                                            # the trace persists
    assert nrn.sim.traces("P")[0, 0].tolist() == [5, -3]
    nrn.step(g_emit=1, q=0)                               # reading clears it
    assert nrn.sim.traces("P")[0, 0].tolist() == [0, 0]


@pytest.mark.parametrize("order,expect", [(0, 42), (1, 7)])
def test_relay_orders(order, expect):
    nrn = Neuron("relay.uc", params={"order": order}, init={"held": 7})
    out = nrn.step(store=1, emit=1, value=42)
    assert out["held_out"][0, 0] == expect
    assert nrn.reg("held")[0, 0] == 42
    assert nrn.step(emit=1)["held_out"][0, 0] == 42

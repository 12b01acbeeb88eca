"""The whole circuit (programs/qlearn.yaml) is Q-learning: an oracle check.

The VM runs the training network; from what the neurons sent (CartPole's state and
reward, the chosen action, epsilon) this test recomputes, with plain Python integers
and the paper's equations, the weight write every turn of the ring must make — and
checks the Q-table after every turn against it, for several agents.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from vm.loader import load_network
from vm.sim import Simulation

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
NET = PROGRAMS / "qlearn.yaml"
T0 = 1            # G8 starts the ring at step 0, so CartPole runs at step 1


def sat8(v):
    return max(-128, min(127, v))


def expected_write(q_prev, a_prev, reward, alpha, q_now):
    """y1 for both actions: the update of Q(s_t, .) from the transition that ends now."""
    if reward == 0 or a_prev == 0:
        return [0, 0]
    if reward > 0:
        m = max(q_now)
        target = 8 + ((m * 4055 + 2048) >> 12)         # 8 + round(0.99 max Q)
    else:
        target = -8
    k = 1 if a_prev > 0 else 0
    err = target - q_prev[k]
    u = (alpha * err + (1 << 14)) >> 15                # alpha/4096 * err / 8, nearest
    new = list(q_prev)
    new[k] = q_prev[k] + u
    new = [min(max(v, -127), 126) for v in new]
    if new[0] == new[1] == 126:
        new[k], new[1 - k] = (126, 125) if u != 0 else (125, 126)
    return [new[0] - q_prev[0], new[1] - q_prev[1]]


# agents and turns of the ring per engine: the reference interpreter is slow (~0.1 s a
# turn of one agent), so one agent for 30 turns; the others 3 agents for 400 turns
SIZES = {"reference": (1, 30)}
SIZE = (3, 400)


@pytest.mark.parametrize("variant", ["paper", "exact", "fresh"])
def test_every_turn_writes_the_q_learning_update(engine, variant):
    """On every engine (the ``engine`` fixture): The paper's write adds y1 = new - old to the weight, old being Q(s_t, .) as read a
    turn earlier; the exact write (qlearn-exact) sets every Q-value whose new value
    differs from that old one; the fresh read (qlearn-fresh) computes from the current
    Q(s_t, .), read again after the previous turn's write."""
    agents, turns = SIZES.get(engine, SIZE)
    exact = variant == "exact"
    net = load_network(PROGRAMS / {"paper": "qlearn.yaml", "exact": "qlearn-exact.yaml",
                                   "fresh": "qlearn-fresh.yaml"}[variant])
    sim = Simulation(net, agents=agents, seed=11, engine=engine)
    spec = yaml.safe_load(NET.read_text())["populations"]["Ip"]["params"]
    edges_th = sorted(set(spec["th_lo"]) - {-(1 << 23)})
    edges_om = sorted(set(spec["om_lo"]) - {-(1 << 23)})
    sim.run(T0)                                        # step 0: only G8 fires
    prev = [None] * agents                             # (s, a, Q(s, .)) of last turn
    writes = failures = 0
    for turn in range(turns):
        W_before = sim.weights("qtable")
        obs = {}
        for k in range(9):
            sim.step()
            if k == 0:
                obs["th"] = sim.get("Cp", "theta_out")[:, 0]
                obs["om"] = sim.get("Cp", "theta_dot_out")[:, 0]
                obs["r"] = sim.get("Cp", "reward_out")[:, 0]
            if k == 1:
                obs["alpha"] = sim.get("Rc", "alpha")[:, 0]
            if k == 3:
                obs["a"] = sim.get("As", "action")[:, 0]
        W_after = sim.weights("qtable")
        for g in range(agents):
            s = int(np.digitize(obs["th"][g], edges_th) * 12
                    + np.digitize(obs["om"][g], edges_om))
            q_now = [int(W_before[g, 0, s]), int(W_before[g, 1, s])]
            want = W_before[g].copy()
            if prev[g] is not None:
                s_prev, a_prev, q_prev = prev[g]
                if variant == "fresh":
                    q_prev = [int(W_before[g, 0, s_prev]), int(W_before[g, 1, s_prev])]
                y = expected_write(q_prev, a_prev, int(obs["r"][g]), int(obs["alpha"][g]),
                                   q_now)
                for act in (0, 1):
                    if exact:
                        if y[act]:
                            want[act, s_prev] = q_prev[act] + y[act]
                    else:
                        want[act, s_prev] = sat8(int(want[act, s_prev]) + y[act])
                writes += any(y)
            assert np.array_equal(W_after[g], want), (turn, g)
            prev[g] = (s, int(obs["a"][g]), q_now)
            failures += int(obs["r"][g]) == -1
    assert writes > turns * agents // 2                # the check is not vacuous
    if turns >= 200:
        assert failures > 0

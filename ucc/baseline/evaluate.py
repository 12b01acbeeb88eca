"""Greedy evaluation of a ucc-policy/1 in gymnasium's CartPole-v0 (200-step limit).

Each trial is one episode of ``gymnasium.make("CartPole-v0")`` (so the TimeLimit of
200 steps is gymnasium's own); the score is the number of steps survived.  The
environment is seeded once with ``seed`` and its resets then continue the stream;
states are binned by the policy's discretization (``ucc.discretization.of_policy``);
ties between the two Q-values are broken by a numpy generator seeded from ``seed``
(``ties="random"``, the default) or always go to action 0, push left (``ties="left"``:
what ``numpy.argmax(Q[s])`` does, the usual gym agent's greedy play).
An agent *solves* CartPole-v0 when its mean over 100 trials is >= 195 (the paper's
criterion).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .. import discretization
from ..policyfile import Policy, PolicyError

SOLVED_MEAN = 195.0
TIES = ("random", "left")


@dataclass
class Evaluation:
    scores: list[int]

    @property
    def mean(self) -> float:
        return float(np.mean(self.scores))

    @property
    def solved(self) -> bool:
        return self.mean >= SOLVED_MEAN

    def to_json(self) -> dict:
        return {"trials": len(self.scores), "mean": self.mean, "solved": self.solved,
                "min": int(min(self.scores)), "max": int(max(self.scores))}


def make_env(env_id: str = "CartPole-v0"):
    import gymnasium as gym
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # "CartPole-v0 is out of date"
        return gym.make(env_id)


def evaluate(policy: Policy, trials: int = 100, seed: int = 0,
             env_id: str = "CartPole-v0", ties: str = "random") -> Evaluation:
    if ties not in TIES:
        raise ValueError(f"ties must be one of {', '.join(TIES)}, not {ties!r}")
    random_ties = ties == "random"
    try:
        state = discretization.of_policy(policy).state
    except ValueError as e:
        raise PolicyError(f"policy: {e}") from None
    q0, q1 = [float(v) for v in policy.q[0]], [float(v) for v in policy.q[1]]
    env = make_env(env_id)
    rng = np.random.default_rng([seed, 0x7E57])
    scores = []
    obs, _ = env.reset(seed=seed)
    for t in range(trials):
        if t:
            obs, _ = env.reset()
        n = 0
        while True:
            s = state(float(obs[2]), float(obs[3]))
            a, b = q0[s], q1[s]
            if a != b:
                act = 0 if a > b else 1
            else:
                act = int(rng.integers(2)) if random_ties else 0
            obs, _, term, trunc, _ = env.step(act)
            n += 1
            if term or trunc:
                break
        scores.append(n)
    env.close()
    return Evaluation(scores)

"""gym.make_vec("ucc/CartPole-v0", num_envs=N): N agents of one batched VM run."""
from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

import ucc  # noqa: F401
from ucc.envs.cartpole import VMCartPoleEnv
from ucc.envs.vector import VMCartPoleVectorEnv


def _make_vec(env_id="ucc/CartPole-v0", n=5):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return gym.make_vec(env_id, num_envs=n)


def test_make_vec_uses_the_vector_entry_point():
    v = _make_vec("ucc/CartPole-v1", 3)
    assert isinstance(v.unwrapped, VMCartPoleVectorEnv)
    assert v.unwrapped.max_episode_steps == 500 and v.num_envs == 3
    ref = gym.make_vec("CartPole-v1", num_envs=3, vectorization_mode="vector_entry_point")
    assert v.single_observation_space == ref.single_observation_space
    assert v.observation_space == ref.observation_space
    assert v.action_space == ref.action_space
    assert v.metadata["autoreset_mode"] == ref.metadata["autoreset_mode"]


def test_each_sub_env_is_a_scalar_env_bit_for_bit():
    """Sub-env k = VMCartPoleEnv reset with seed + k and gymnasium's TimeLimit,
    next-step autoreset included (a short limit makes truncations happen)."""
    n, limit, seed = 4, 25, 8
    vec = VMCartPoleVectorEnv(num_envs=n, max_episode_steps=limit)
    singles = [VMCartPoleEnv() for _ in range(n)]
    obs, _ = vec.reset(seed=seed)
    for k, e in enumerate(singles):
        o, _ = e.reset(seed=seed + k)
        assert np.array_equal(obs[k], o)
    steps = [0] * n
    done = [False] * n
    rng = np.random.default_rng(0)
    seen = {"term": 0, "trunc": 0}
    for _ in range(120):
        a = rng.integers(2, size=n)
        obs, rew, term, trunc, _ = vec.step(a)
        for k, e in enumerate(singles):
            if done[k]:                        # next-step autoreset
                o, _ = e.reset()
                r, t, tr = 0.0, False, False
                steps[k] = 0
            else:
                o, r, t, _, _ = e.step(int(a[k]))
                steps[k] += 1
                tr = steps[k] >= limit
            assert np.array_equal(obs[k], o), k
            assert (rew[k], term[k], trunc[k]) == (r, t, tr), k
            done[k] = t or tr
            seen["term"] += t
            seen["trunc"] += tr
    assert seen["term"] >= 3 and seen["trunc"] >= 1


def test_reset_state_and_errors():
    v = VMCartPoleVectorEnv(num_envs=3)
    obs, _ = v.reset(options={"state": [0.1, 0.0, -0.05, 0.5]})
    assert obs.shape == (3, 4) and np.all(v.q12_state == [410, 0, -205, 2048])
    s = np.array([[0.0, 0.0, 0.0, 0.0], [0.1, 0.2, 0.05, 0.0], [0, 0, -0.1, 1.0]])
    obs, _ = v.reset(options={"state": s})
    assert np.allclose(obs, s, atol=0.5 / 4096)
    for bad in ([0, 0, 0], np.zeros((2, 4)), [0, 0, 0.7, 0], "abcd"):
        with pytest.raises(ValueError, match=r"options\['state'\]"):
            v.reset(options={"state": bad})
    with pytest.raises(ValueError, match="invalid"):
        v.step(np.array([0, 1]))
    with pytest.raises(ValueError, match="invalid"):
        v.step(np.array([0, 1, 2]))
    with pytest.raises(ValueError, match="do not render"):
        VMCartPoleVectorEnv(num_envs=2, render_mode="rgb_array")


def test_seeded_resets_are_reproducible_and_distinct():
    v = VMCartPoleVectorEnv(num_envs=6)
    a, _ = v.reset(seed=1)
    b, _ = v.reset(seed=1)
    assert np.array_equal(a, b) and len({tuple(r) for r in a}) == 6
    assert np.abs(a).max() <= 0.05

"""The VM CartPole as a gymnasium environment: registration, API, bit-exactness."""
from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.classic_control.cartpole import CartPoleEnv
from gymnasium.utils.env_checker import check_env

import ucc
from ucc.envs.cartpole import VMCartPoleEnv, default_program, seed_register, to_q12
from ucc.fixedpoint.cartpole import neuron_step, reset
from ucc.fixedpoint.lcg import LCG


@pytest.fixture(scope="module")
def env():
    return VMCartPoleEnv()


def test_registered_with_gymnasium_specs():
    for env_id, steps, thr in (("ucc/CartPole-v0", 200, 195.0),
                               ("ucc/CartPole-v1", 500, 475.0)):
        spec = gym.spec(env_id)
        assert spec.max_episode_steps == steps and spec.reward_threshold == thr
        assert spec.entry_point == "ucc.envs.cartpole:VMCartPoleEnv"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        e = gym.make("ucc/CartPole-v0")
    assert isinstance(e.unwrapped, VMCartPoleEnv)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        e = gym.make("ucc:ucc/CartPole-v1", engine="batched")
    assert e.spec.max_episode_steps == 500 and e.unwrapped.engine == "batched"


IMPORT_CHECK = """
import sys
{first}
import ucc
assert 'vm.loader' not in sys.modules and 'ucc.frontend' not in sys.modules
print('gymnasium' in sys.modules)
import gymnasium
assert 'ucc/CartPole-v0' in gymnasium.registry and 'ucc/CartPole-v1' in gymnasium.registry
assert 'vm.loader' not in sys.modules and 'ucc.frontend' not in sys.modules
"""


@pytest.mark.parametrize("first", ["", "import gymnasium"])
def test_import_registers_without_compiling(first):
    """`import ucc` neither compiles nor imports gymnasium (0.2 s); the ids appear
    as soon as gymnasium is imported, before or after ucc."""
    r = subprocess.run([sys.executable, "-c", IMPORT_CHECK.format(first=first)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == ("True" if first else "False")


def test_spaces_are_gymnasium_cartpoles(env):
    ref = CartPoleEnv()
    assert env.action_space == ref.action_space
    assert env.observation_space == ref.observation_space
    assert env.observation_space.dtype == np.float32


@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
def test_check_env(render_mode):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")      # the +-inf velocity bounds are gymnasium's
        check_env(VMCartPoleEnv(render_mode=render_mode), skip_render_check=False)


def test_reset_seed_maps_to_the_neurons_lcg(env):
    for s in (0, 1, 12345, 2**40):
        env.reset(seed=s)
        g = LCG(seed_register(s))
        assert env.q12_state == reset(g)
        env.reset()                     # continues the neuron's stream
        assert env.q12_state == reset(g)
    assert seed_register(7) == seed_register(7) and seed_register(7) != seed_register(8)
    a, _ = env.reset(seed=3)
    b, _ = env.reset(seed=3)
    assert np.array_equal(a, b) and a.dtype == np.float32
    assert np.array_equal(a * 4096, np.array(env.q12_state))


def test_unseeded_first_reset_uses_np_random():
    a, b = VMCartPoleEnv(), VMCartPoleEnv()
    a.np_random, _ = gym.utils.seeding.np_random(5)
    b.np_random, _ = gym.utils.seeding.np_random(5)
    assert np.array_equal(a.reset()[0], b.reset()[0])


def _model_regs(env):
    sim = env._sim
    return {k: int(sim.get("cp", k)[0, 0])
            for k in ("x", "x_dot", "theta", "theta_dot", "seed", "fresh")}


def test_trajectory_is_the_bit_exact_model(engine):
    """On every engine (the ``engine`` fixture): every observation, reward and
    termination equals ucc.fixedpoint.cartpole's neuron_step with gate = hold = 1
    (restart = 1 on reset)."""
    env = VMCartPoleEnv(engine=engine)
    rng = np.random.default_rng(4)
    env.reset(seed=11)
    regs = {"x": 0, "x_dot": 0, "theta": 0, "theta_dot": 0, "seed": seed_register(11),
            "fresh": 1}
    regs = neuron_step(regs, 0, gate=1, restart=1, hold=1)["regs"]
    assert env.q12_state == (regs["x"], regs["x_dot"], regs["theta"], regs["theta_dot"])
    steps = 600
    fails = 0
    for _ in range(steps):
        a = int(rng.integers(2))
        obs, rew, term, trunc, _ = env.step(a)
        r = neuron_step(regs, 1 if a else -1, gate=1, hold=1)
        regs, out = r["regs"], r["out"]
        assert tuple(int(v) for v in obs * 4096) == (out["x"], out["x_dot"], out["theta"],
                                                      out["theta_dot"])
        assert term == (out["reward"] == -1) and rew == 1.0 and not trunc
        assert _model_regs(env) == regs
        sim = env._sim       # the direct port reads are what the public API sees
        assert [int(sim.get("cp", p)[0, 0]) for p in
                ("x_out", "x_dot_out", "theta_out", "theta_dot_out", "reward_out")] == \
            [out["x"], out["x_dot"], out["theta"], out["theta_dot"], out["reward"]]
        assert sim.sent("cp", "reward_out")[0, 0]
        if term:
            fails += 1
            env.reset()
            regs = neuron_step(regs, -1, gate=1, restart=1, hold=1)["regs"]
            assert _model_regs(env) == regs
    assert fails >= 3


def test_reset_to_a_given_state(env):
    s = [0.1, -0.5, 0.05, 1.25]
    obs, info = env.reset(options={"state": s})
    assert info == {}
    assert env.q12_state == tuple(to_q12(v) for v in s) == (410, -2048, 205, 5120)
    assert np.allclose(obs, s, atol=0.5 / 4096)
    assert int(env._sim.get("cp", "fresh")[0, 0]) == 0
    # round to nearest, ties up
    env.reset(options={"state": np.array([1.4 / 4096, -1.6 / 4096, 2.5 / 4096, 0.0])})
    assert env.q12_state == (1, -2, 3, 0)
    # the next step continues from it (no new start state is drawn)
    o, r, term, _, _ = env.step(1)
    assert r == 1.0 and not term and o[0] == pytest.approx(1 / 4096)


def test_state_attribute_like_gymnasiums(env):
    env.reset(seed=0)
    env.state = np.array([0.5, 0.25, -0.1, 0.0])
    assert env.q12_state == (2048, 1024, -410, 0)
    assert np.array_equal(env.state, np.array([2048, 1024, -410, 0]) / 4096)
    o, r, term, _, _ = env.step(0)
    assert not term and o[0] == pytest.approx((2048 + round(1024 * 0.02)) / 4096)
    with pytest.raises(ValueError, match="outside"):
        env.state = [9.0, 0, 0, 0]


@pytest.mark.parametrize("bad", [[0.0, 0.0, 0.0], [0, 0, float("nan"), 0], "abcd",
                                 [5.0, 0, 0, 0], [0, 0, 0.6, 0], [0, 17.0, 0, 0], None])
def test_bad_reset_state_is_a_clear_error(env, bad):
    if bad is None:
        with pytest.raises(ValueError, match="unknown reset option"):
            env.reset(options={"sate": [0, 0, 0, 0]})
        return
    with pytest.raises(ValueError, match=r"options\['state'\]"):
        env.reset(options={"state": bad})


def test_terminal_observation_then_steps_beyond(env):
    env.reset(options={"state": [0.0, 0.0, 0.2, 2.0]})
    obs, r, term, trunc, _ = env.step(0)
    assert term and r == 1.0 and obs[2] > env.theta_threshold_radians    # the failed state
    with pytest.warns(UserWarning, match="already returned terminated"):
        obs2, r2, term2, _, _ = env.step(0)
    assert term2 and r2 == 0.0 and obs2[2] > obs[2]     # keeps integrating, like gymnasium
    obs3, _ = env.reset(seed=1)
    assert np.all(np.abs(obs3) <= 0.05)


def test_step_errors():
    e = VMCartPoleEnv()
    with pytest.raises(RuntimeError, match="reset"):
        e.step(0)
    e.reset(seed=0)
    for a in (2, -1, 0.5, "left"):
        with pytest.raises(ValueError, match="invalid"):
            e.step(a)
    e.step(np.int64(1))


def test_render_rgb_array():
    e = VMCartPoleEnv(render_mode="rgb_array")
    e.reset(options={"state": [-1.0, 0, 0.15, 0]})
    f1 = e.render()
    e.reset(options={"state": [1.0, 0, -0.15, 0]})
    f2 = e.render()
    assert f1.shape == (400, 600, 3) and f1.dtype == np.uint8
    assert (f1 != 255).any() and not np.array_equal(f1, f2)
    with pytest.warns(UserWarning, match="render mode"):
        assert VMCartPoleEnv().render() is None


def test_the_builtin_program_and_missing_program_error(tmp_path):
    """In a checkout the built-in programs are its programs/ folder (an installed
    package's own copy: .ci/run's wheel check)."""
    from pathlib import Path
    assert default_program() == Path(ucc.__file__).resolve().parent.parent / \
        "programs" / "cartpole.uc"
    assert default_program().is_file()
    with pytest.raises(FileNotFoundError, match="cartpole.uc|nope.uc") as e:
        VMCartPoleEnv(program=tmp_path / "nope.uc")
    assert "nope.uc" in str(e.value) and "program=PATH" in str(e.value)

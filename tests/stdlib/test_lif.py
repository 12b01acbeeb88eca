"""The library's LIF (ucc/stdlib/lif.uc, template lif) is bit-exact with Lava's
PyLifModelBitAcc: the template runs in the VM beside the independent model
(tests/stdlib/models.py) over random parameter sets and inputs, step by step."""
from __future__ import annotations

import os

import numpy as np
import pytest

from tests.stdlib.models import MAX, lava_lif_step
from tests.support.harness import Neuron
from ucc.library import template_path

N = 240          # neurons, each with its own parameters
STEPS = 400


def _params(rng):
    """Random parameters, with the corners (0, 1, 4095 decays; extreme bias and
    threshold) over-represented."""
    def pick(corners, lo, hi):
        return np.where(rng.random(N) < 0.4, rng.choice(corners, N),
                        rng.integers(lo, hi + 1, N))
    return {"du": pick([0, 1, 2, 4094, 4095], 0, 4095),
            "dv": pick([0, 1, 2, 4094, 4095], 0, 4095),
            "bias_mant": pick([-4096, -1, 0, 1, 4095], -4096, 4095),
            "bias_exp": rng.integers(0, 8, N),
            "vth": pick([0, 1, 131071], 0, 131071)}


def _inputs(rng, step):
    """int16 inputs: large ones (wrap the current, clip the voltage), small ones and
    silence, by phases."""
    phase = (step // 50) % 4
    if phase == 0:
        return rng.integers(-32768, 32768, N)
    if phase == 1:
        return np.full(N, 32767) * np.where(np.arange(N) % 2, 1, -1)
    if phase == 2:
        return rng.integers(-64, 65, N)
    return np.zeros(N, dtype=np.int64)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_lif_is_bit_exact_with_lava(seed):
    _compare(seed, STEPS, "batched")


def test_lif_is_bit_exact_on_every_engine(engine):
    _compare(4, 120, engine)


def _compare(seed: int, steps: int, engine: str) -> None:
    """The template beside the model for ``steps`` steps on ``engine``."""
    rng = np.random.default_rng(seed)
    p = _params(rng)
    # a few neurons start at Lava's u = 2^23 (u_neg = -2^23), the value two's-complement
    # wrapping would lose, and at the voltage's limits
    u0 = np.where(np.arange(N) % 7 == 0, MAX, rng.integers(-MAX + 1, MAX + 1, N))
    v0 = np.clip(rng.integers(-MAX, MAX, N), -MAX + 1, MAX - 1)
    init = {"u_neg": list(map(int, -u0)), "v": list(map(int, v0))}
    n = Neuron(os.path.abspath(template_path("lif")), size=N,
               params={k: list(map(int, v)) for k, v in p.items()}, init=init,
               engine=engine)
    u, v = u0.astype(np.int64), v0.astype(np.int64)
    seen = {"wrap": 0, "u_max": 0, "clip": 0, "spike": 0}
    for step in range(steps):
        a = _inputs(rng, step).astype(np.int64)
        out = n.step(a_in=a[None, :])
        u_prev = u
        u, v, spikes = lava_lif_step(u, v, a, p["du"], p["dv"], p["bias_mant"],
                                     p["bias_exp"], p["vth"])
        np.testing.assert_array_equal(-n.reg("u_neg")[0], u, err_msg=f"u, step {step}")
        np.testing.assert_array_equal(n.reg("v")[0], v, err_msg=f"v, step {step}")
        np.testing.assert_array_equal(out["s_out?"][0], spikes, err_msg=f"step {step}")
        seen["wrap"] += int(np.sum(np.abs(u - u_prev) > MAX))
        seen["u_max"] += int(np.sum(u_prev == MAX))
        seen["clip"] += int(np.sum(np.abs(v) == MAX - 1))
        seen["spike"] += int(np.sum(spikes))
    # the run went through the corners it is meant to test
    assert all(seen.values()), seen


def test_model_matches_lava_documented_cases():
    """The independent model itself, on hand-worked cases of Lava's equations."""
    z = np.zeros(1, dtype=np.int64)
    one = np.ones(1, dtype=np.int64)
    # du = 0 still decays the current by 1/4096 (Loihi's offset): 4096 -> 4095
    u, v, s = lava_lif_step(4096 * one, z, z, z, z, z, z, 100 * one)
    assert (u[0], v[0], s[0]) == (4095, 4095, False)
    # rounding toward zero: -4097 * 4095 / 4096 = -4095.9998 -> -4095 (a floor: -4096)
    u, _, _ = lava_lif_step(-4097 * one, z, z, z, z, z, z, z)
    assert u[0] == -4095
    # a_in << 6, and u wraps into (-2^23, 2^23]: 2^23 stays, 2^23 + 1 wraps
    u, _, _ = lava_lif_step(z, z, (MAX >> 6) * one, 4095 * one, z, z, z, z)
    assert u[0] == MAX
    u, _, _ = lava_lif_step(z, z, -(MAX >> 6) * one, 4095 * one, z, z, z, z)
    assert u[0] == MAX
    # bias = mant << exp, threshold vth << 6, spike when v > threshold, then reset
    _, v, s = lava_lif_step(z, z, z, z, 4095 * one, 3 * one, 6 * one, 3 * one)
    assert (v[0], s[0]) == (192, False)          # v = 3 << 6 = 192, not > 3 << 6
    _, v, s = lava_lif_step(z, z, z, z, 4095 * one, 3 * one, 6 * one, 2 * one)
    assert (v[0], s[0]) == (0, True)             # 192 > 2 << 6: a spike, and v = 0

"""Fidelity of the fixed-point CartPole (ucc.fixedpoint.cartpole) against gymnasium."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ucc.fixedpoint import cartpole as fc
from ucc.fixedpoint import lcg, ops

Q = 4096.0
LSB = 1 / Q
PAPER_THACC, PAPER_XACC = 0.03632, 0.00166          # the paper's stated max errors
G, MP, L, M, PML = 9.8, 0.1, 0.5, 1.1, 0.05


def _float_acc(theta, theta_dot, force, sin_f, cos_f):
    s, c = sin_f(theta), cos_f(theta)
    temp = (force + PML * theta_dot ** 2 * s) / M
    ta = (G * s - c * temp) / (L * (4.0 / 3.0 - MP * c * c / M))
    return ta, temp - PML * ta * c / M


def _paper_sin(t):
    return 0.98214 * t


def _paper_cos(t):
    return 1.0 - 0.00012052 * (t * Q) ** 2 / Q


def _states(n, seed=1):
    """Random Q12 states inside the failure thresholds, realistic velocities."""
    rng = np.random.default_rng(seed)
    x = rng.integers(-fc.X_LIM, fc.X_LIM + 1, n)
    xd = rng.integers(-3 * 4096, 3 * 4096 + 1, n)
    th = rng.integers(-fc.TH_LIM, fc.TH_LIM + 1, n)
    thd = rng.integers(-3 * 4096, 3 * 4096 + 1, n)
    return [tuple(int(v) for v in s) for s in zip(x, xd, th, thd)]


@pytest.fixture(scope="module")
def gym_env():
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv
    env = CartPoleEnv()
    env.reset(seed=0)
    return env


# ---------------------------------------------------------------- helpers == ISA
@pytest.mark.parametrize("name", ["add", "sub", "adds", "subs", "mul", "mulsh", "mulshr",
                                  "srai", "srari", "abs", "min", "max", "slt", "mulm",
                                  "addm"])
def test_helpers_match_isa_semantics(name):
    from ucc.isa.kernels import Scalar
    from ucc.isa.table import BY_NAME
    ins = BY_NAME[name]
    m = Scalar(24, 16)
    fn = {"abs": ops.abs_, "min": ops.min_, "max": ops.max_}.get(name, getattr(ops, name, None))
    rng = np.random.default_rng(7)
    old = ops.STRICT
    ops.STRICT = False
    try:
        for _ in range(400):
            a, b = (int(v) for v in rng.integers(-(1 << 23), 1 << 23, 2))
            if rng.random() < 0.5:
                a, b = a >> int(rng.integers(0, 20)), b >> int(rng.integers(0, 20))
            n = int(rng.integers(0, 32))
            want, _ = m.bound(ins.sem(m, a, b, n), ins.policy)
            if name in ("mulsh", "mulshr"):
                got = fn(a, b, n)
            elif name in ("srai", "srari"):
                got = fn(a, n)
            elif name == "abs":
                got = fn(a)
            else:
                got = fn(a, b)
            assert got == want, (name, a, b, n)
    finally:
        ops.STRICT = old


def test_strict_mode_catches_overflow():
    with pytest.raises(ops.FixedOverflow):
        ops.add(ops.HI, 1)
    with pytest.raises(ops.FixedOverflow):
        ops.mulshr(1 << 22, 1 << 22, 12)
    with pytest.raises(ops.FixedOverflow):
        ops.ldi(1 << 21)


# ---------------------------------------------------------------- accelerations
def test_accelerations_within_budget():
    worst = np.zeros(4)       # thacc vs gym, xacc vs gym, thacc fixed-only, xacc fixed-only
    for st in _states(600):
        _, _, th, thd = st
        t, td = th / Q, thd / Q
        for a in (0, 1):
            f = 10.0 if a else -10.0
            acc = fc.accelerations(th, thd, a)
            ta, xa = acc["thetaacc"] / 65536, acc["xacc"] / 65536
            g_ta, g_xa = _float_acc(t, td, f, math.sin, math.cos)          # gymnasium's
            p_ta, p_xa = _float_acc(t, td, f, _paper_sin, _paper_cos)      # same approx.
            e = np.array([abs(ta - g_ta), abs(xa - g_xa), abs(ta - p_ta), abs(xa - p_xa)])
            worst = np.maximum(worst, e)
            # the integer arithmetic adds little to the approximations' own error
            assert e[2] < 5e-4 and e[3] < 1e-4, (st, a, e)
            # versus gymnasium: the approximation error plus the fixed-point part
            assert e[0] <= abs(p_ta - g_ta) + 5e-4 and e[1] <= abs(p_xa - g_xa) + 1e-4
    # The paper's sin/cos alone reach 0.0383 rad/s^2 and 0.0018 m/s^2 over this box
    # (docs/cartpole.md); allow that, and make sure we are in the paper's regime.
    assert worst[0] < PAPER_THACC * 1.07 and worst[1] < PAPER_XACC * 1.12, worst
    assert worst[0] > 0.02          # the test can see the sin approximation at all


def test_gym_formula_is_gymnasiums(gym_env):
    env = gym_env
    env.state = np.array([0.1, -0.3, 0.12, 0.7])
    env.steps_beyond_terminated = None
    obs, *_ = env.step(1)
    ta, xa = _float_acc(0.12, 0.7, 10.0, math.sin, math.cos)
    assert obs[3] == pytest.approx(0.7 + 0.02 * ta, abs=1e-6)
    assert obs[1] == pytest.approx(-0.3 + 0.02 * xa, abs=1e-6)


# ---------------------------------------------------------------- one step vs gymnasium
def test_step_matches_gymnasium(gym_env):
    env = gym_env
    # tolerance per component: rounding of the Q12 result (1/2 LSB), plus tau times the
    # acceleration budget, plus float32 observations
    tol = np.array([1.0 * LSB, 1.0 * LSB + 0.02 * 0.0019, 1.0 * LSB,
                    1.0 * LSB + 0.02 * 0.0388])
    disagree_far = 0
    for st in _states(400, seed=2):
        for a in (0, 1):
            env.state = np.array([v / Q for v in st], dtype=np.float64)
            env.steps_beyond_terminated = None
            obs, _, g_term, _, _ = env.step(a)
            g_state = env.state
            new, term = fc.step(st, a)
            diff = np.abs(np.array(new) / Q - g_state)
            assert np.all(diff <= tol), (st, a, diff / LSB)
            if term != g_term:
                # only within one fixed-point unit of a threshold
                near = (abs(abs(g_state[0]) - 2.4) <= 2 * LSB
                        or abs(abs(g_state[2]) - 12 * 2 * math.pi / 360) <= 2 * LSB)
                disagree_far += not near
    assert disagree_far == 0


def test_thresholds_are_gymnasiums():
    assert fc.X_LIM == math.floor(2.4 * 4096)
    assert fc.TH_LIM == math.floor(12 * 2 * math.pi / 360 * 4096)
    x_ok = (fc.X_LIM, 0, 0, 0)
    assert not fc.step(x_ok, 1)[1] and fc.step((fc.X_LIM + 1, 0, 0, 0), 1)[1]
    assert fc.step((0, 0, fc.TH_LIM + 1, 0), 1)[1]
    assert fc.step((0, 0, -(fc.TH_LIM + 1), 0), 0)[1]


def test_long_run_stays_in_24_bits():
    """Strict mode: a random-action run with resets never overflows, nor do
    extreme velocities."""
    g = lcg.LCG(12345)
    st = fc.reset(g)
    rng = np.random.default_rng(3)
    fails = 0
    for _ in range(3000):
        st, term = fc.step(st, int(rng.integers(2)))
        if term:
            fails += 1
            st = fc.reset(g)
    assert fails > 50
    for xd in (-40960, 40960):
        for thd in (-40960, 40960):
            for th in (-1712, 1712):        # +-0.418 rad
                for a in (0, 1):
                    fc.step((0, xd, th, thd), a)


# ---------------------------------------------------------------- resets
def test_lcg_constants_and_full_period():
    assert lcg.A == 65793 == (1 << 16) + (1 << 8) + 1 and lcg.C == 4282663
    assert lcg.next_x(0) == 4282663
    assert lcg.next_x(1) == (65793 + 4282663) % (1 << 23)
    # Hull-Dobell: c odd, a - 1 divisible by 4 -> full period 2^23
    assert lcg.C % 2 == 1 and (lcg.A - 1) % 4 == 0
    # the LCG as the ISA computes it: mulm (mod 2^24), addm, zext 23
    x = 5_000_001
    assert ops.zext(ops.addm(ops.mulm(x, lcg.A), 4282663 - (1 << 23)), 23) == lcg.next_x(x)


def test_resets_uniform():
    g = lcg.LCG(2024)
    n = 20000
    v = np.array([fc.reset(g) for _ in range(n // 4 + 1)]).ravel()[:n]
    assert v.min() == -204 and v.max() == 204
    u = np.sort(v / Q)
    # KS distance to U[-0.05, 0.05] (allowing the half-LSB discretisation)
    cdf = (u + 0.05) / 0.1
    k = np.arange(1, n + 1) / n
    d = max(np.max(k - cdf), np.max(cdf - (k - 1 / n)))
    assert d < 1.63 / math.sqrt(n) + 0.5 * LSB / 0.1 + 1 / 409, d
    # chi-square over 10 equal bins (df 9, p = 0.001 -> 27.88)
    counts, _ = np.histogram(v, bins=np.linspace(-204.5, 204.5, 11))
    exp = n / 10
    assert np.sum((counts - exp) ** 2 / exp) < 27.88
    # a broken reset (low bits of the LCG) must fail the same test
    g = lcg.LCG(2024)
    bad = np.array([(g.next() & 0xFF) * 409 // 256 - 204 for _ in range(n)])
    counts, _ = np.histogram(bad[::4], bins=np.linspace(-204.5, 204.5, 11))
    assert np.sum((counts - n / 40) ** 2 / (n / 40)) > 27.88


def test_neuron_step_resets_on_failure():
    regs = {"x": 0, "x_dot": 0, "theta": fc.TH_LIM, "theta_dot": 4096, "seed": 99,
            "fresh": 0}
    r = fc.neuron_step(regs, 1)
    assert r["out"]["reward"] == -1
    assert all(-204 <= r["regs"][k] <= 204 for k in ("x", "x_dot", "theta", "theta_dot"))
    assert r["regs"]["seed"] != 99
    regs = {"x": 0, "x_dot": 0, "theta": 0, "theta_dot": 0, "seed": 99, "fresh": 0}
    r = fc.neuron_step(regs, 1)
    assert r["out"]["reward"] == 1 and r["regs"]["seed"] == 99
    assert fc.neuron_step(regs, 1, gate=0) == {"regs": regs, "out": {}}
    r = fc.neuron_step({**regs, "fresh": 1}, 1)
    assert r["out"]["reward"] == 0 and r["regs"]["fresh"] == 0 and r["regs"]["seed"] != 99

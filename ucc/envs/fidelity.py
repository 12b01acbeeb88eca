"""How closely ``ucc/CartPole-v0`` follows gymnasium's ``CartPoleEnv`` (docs/env.md).

One step from the same state: the VM env starts from ``reset(options={"state": s})``,
gymnasium's from the observation that reset returned (exactly the Q12 state / 4096, so
both start from the same point), both take the same action, and the accelerations
are recovered from the velocity changes, ``a = (v' - v) / tau``.

Allowance (exact): the neuron's velocity increment is
``round(a_fixed * tau' * 4096)`` in Q12 with ``tau' = 335544 / 2^24`` (tau in Q24), so
``|dv/tau - a_gym| <= |a_fixed - a_gym| + 0.5 / (4096 tau) + |a| (1 - tau'/tau)``:
half a Q12 unit of velocity over one step, 0.0061035 rad/s^2 (m/s^2), plus
9.5e-7 relative for tau's rounding (<= 1.6e-5 at 16 rad/s^2).  Comparing from an
unquantised start state instead would add the start state's own rounding, another
half unit: 1/4096/tau = 0.0122 in all.

    python -m ucc.envs.fidelity [--states 2000] [--seed 1]     # prints the table
"""
from __future__ import annotations

import argparse
import math
import warnings

import numpy as np

from ucc.fixedpoint.cartpole import K_TAU

ONE = 4096
TAU = 0.02
THETA_LIMIT = 12 * 2 * math.pi / 360
X_LIMIT = 2.4
PAPER = {"theta_acc": 0.03632, "x_acc": 0.00166}      # the paper's stated budget
# the neuron's arithmetic vs gymnasium, measured on the grid |theta| <= 857/4096,
# |theta_dot| <= 3 (docs/cartpole.md): the paper's sin/cos alone exceed its budget
MODEL = {"theta_acc": 0.038512, "x_acc": 0.001830}
SIN_OK_THETA = 0.155      # |theta| up to which the paper's sin/cos meet its budget
HALF_LSB = 0.5 / (ONE * TAU)                          # 0.006103515625
TAU_REL = 1.0 - K_TAU / 2 ** 24 / TAU                 # 9.5e-7


def allowance(budget: float, acc: float) -> float:
    """The largest |dv/tau - a_gym| consistent with |a_fixed - a_gym| <= budget."""
    return budget + HALF_LSB + abs(acc) * TAU_REL + 1e-12


def random_states(rng: np.random.Generator, n: int, theta_max: float = THETA_LIMIT,
                  x_dot_max: float = 2.0, theta_dot_max: float = 3.0) -> np.ndarray:
    """States inside the failure thresholds with realistic velocities (balancing runs
    stay within |x_dot| < 2 m/s, |theta_dot| < 3 rad/s)."""
    return np.column_stack([rng.uniform(-X_LIMIT, X_LIMIT, n),
                            rng.uniform(-x_dot_max, x_dot_max, n),
                            rng.uniform(-theta_max, theta_max, n),
                            rng.uniform(-theta_dot_max, theta_dot_max, n)])


def threshold_states(rng: np.random.Generator, n: int) -> np.ndarray:
    """States whose next step lands near a failure threshold (tests termination)."""
    s = random_states(rng, n)
    near_x = rng.random(n) < 0.5
    sign = rng.choice([-1.0, 1.0], n)
    far = ~near_x
    # x' = x + tau x_dot lands within a few mm (theta': mrad) of +-threshold
    s[near_x, 0] = (sign[near_x] * X_LIMIT - s[near_x, 1] * TAU
                    + rng.normal(0, 0.002, near_x.sum()))
    s[far, 2] = (sign[far] * THETA_LIMIT - s[far, 3] * TAU
                 + rng.normal(0, 0.001, far.sum()))
    s[:, 0] = np.clip(s[:, 0], -3.9, 3.9)
    s[:, 2] = np.clip(s[:, 2], -0.45, 0.45)
    return s


def make_pair(engine: str = "reference"):
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv

    from .cartpole import VMCartPoleEnv
    vm_env, gym_env = VMCartPoleEnv(engine=engine), CartPoleEnv()
    gym_env.reset(seed=0)
    return vm_env, gym_env


def compare(states: np.ndarray, actions=(0, 1), pair=None) -> dict[str, np.ndarray]:
    """One step of both environments from each state and action: per-sample arrays."""
    vm_env, gym_env = pair or make_pair()
    cols: dict[str, list] = {k: [] for k in (
        "theta", "action", "theta_acc_gym", "x_acc_gym", "theta_acc_err", "x_acc_err",
        "x_err", "theta_err", "term_vm", "term_gym", "near_threshold")}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for s in states:
            for a in actions:
                o0, _ = vm_env.reset(options={"state": list(s)})
                o1, _, term_vm, _, _ = vm_env.step(a)
                s0 = np.array(o0, dtype=np.float64)
                gym_env.state = s0.copy()
                gym_env.steps_beyond_terminated = None
                _, _, term_gym, _, _ = gym_env.step(a)
                g1 = np.asarray(gym_env.state, dtype=np.float64)
                v1 = np.array(o1, dtype=np.float64)
                tha_g, xa_g = (g1[3] - s0[3]) / TAU, (g1[1] - s0[1]) / TAU
                cols["theta"].append(s0[2])
                cols["action"].append(a)
                cols["theta_acc_gym"].append(tha_g)
                cols["x_acc_gym"].append(xa_g)
                cols["theta_acc_err"].append(abs((v1[3] - s0[3]) / TAU - tha_g))
                cols["x_acc_err"].append(abs((v1[1] - s0[1]) / TAU - xa_g))
                cols["x_err"].append(abs(v1[0] - g1[0]))
                cols["theta_err"].append(abs(v1[2] - g1[2]))
                cols["term_vm"].append(bool(term_vm))
                cols["term_gym"].append(bool(term_gym))
                cols["near_threshold"].append(
                    abs(abs(g1[0]) - X_LIMIT) <= 1 / ONE
                    or abs(abs(g1[2]) - THETA_LIMIT) <= 1 / ONE)
    return {k: np.array(v) for k, v in cols.items()}


def over_budget(r: dict[str, np.ndarray], budget: dict[str, float]) -> np.ndarray:
    """Samples whose recovered acceleration misses ``budget`` + the exact allowance."""
    bad_t = r["theta_acc_err"] > np.array([allowance(budget["theta_acc"], a)
                                           for a in r["theta_acc_gym"]])
    bad_x = r["x_acc_err"] > np.array([allowance(budget["x_acc"], a)
                                       for a in r["x_acc_gym"]])
    return bad_t | bad_x


# ---------------------------------------------------------------- resets
def reset_states(env, n: int, seed: int) -> np.ndarray:
    """``n`` start states (Q12 integers, (n, 4)): reset(seed=seed), then reset()."""
    out = []
    for k in range(n):
        env.reset(seed=seed if k == 0 else None)
        out.append(env.unwrapped.q12_state)
    return np.array(out, dtype=np.int64)


def ks_uniform(values: np.ndarray, lo: float, hi: float) -> float:
    """Kolmogorov-Smirnov statistic of ``values`` against the uniform law on [lo, hi]."""
    v = np.sort(np.asarray(values, dtype=np.float64))
    n = len(v)
    cdf = np.clip((v - lo) / (hi - lo), 0.0, 1.0)
    i = np.arange(1, n + 1)
    return float(max((i / n - cdf).max(), (cdf - (i - 1) / n).max()))


def ks_critical(n: int, alpha: float = 0.001) -> float:
    """Asymptotic KS critical value sqrt(-ln(alpha/2) / 2) / sqrt(n)."""
    return math.sqrt(-math.log(alpha / 2) / 2) / math.sqrt(n)


def chi_square_bins(q: np.ndarray, bins: int = 10, lo: int = -204, hi: int = 204):
    """Chi-square statistic of Q12 integers in ``bins`` equal bins of [-0.05, 0.05],
    the expected counts those of the uniform law on the integers lo..hi."""
    edges = np.linspace(-0.05, 0.05, bins + 1) * ONE
    levels = np.arange(lo, hi + 1)
    idx = np.clip(np.searchsorted(edges, levels, side="right") - 1, 0, bins - 1)
    p = np.bincount(idx, minlength=bins) / len(levels)
    qi = np.clip(np.searchsorted(edges, q, side="right") - 1, 0, bins - 1)
    obs = np.bincount(qi, minlength=bins)
    exp = p * len(q)
    return float(((obs - exp) ** 2 / exp).sum()), bins - 1


CHI2_999 = {9: 27.877, 19: 43.820}       # chi-square quantiles at 0.999 (df 9, 19)


# ---------------------------------------------------------------- report
def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m ucc.envs.fidelity")
    ap.add_argument("--states", type=int, default=2000)
    ap.add_argument("--resets", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    pair = make_pair()
    full = compare(random_states(rng, args.states), pair=pair)
    narrow = compare(random_states(rng, args.states, theta_max=SIN_OK_THETA), pair=pair)
    edge = compare(threshold_states(rng, args.states), pair=pair)
    print(f"one step from {args.states} random states x 2 actions (seed {args.seed}); "
          f"allowance = budget + {HALF_LSB:.6f} (+ |a| * {TAU_REL:.2e})")
    print("| states | max theta_acc err (rad/s^2) | max x_acc err (m/s^2) | "
          "max x err (m) | max theta err (rad) | over paper budget + allowance |")
    for name, r in (("|theta| <= 0.2094 (thresholds)", full),
                    (f"|theta| <= {SIN_OK_THETA}", narrow)):
        print(f"| {name} | {r['theta_acc_err'].max():.6f} | {r['x_acc_err'].max():.6f} | "
              f"{r['x_err'].max():.2e} | {r['theta_err'].max():.2e} | "
              f"{int(over_budget(r, PAPER).sum())} of {len(r['theta'])} |")
    print(f"paper budget + allowance: theta_acc {allowance(PAPER['theta_acc'], 0):.6f}, "
          f"x_acc {allowance(PAPER['x_acc'], 0):.6f}; model bound + allowance: "
          f"{allowance(MODEL['theta_acc'], 0):.6f}, {allowance(MODEL['x_acc'], 0):.6f}")
    bad = over_budget(full, PAPER)
    if bad.any():
        print(f"over the paper's budget only at |theta| >= {np.abs(full['theta'][bad]).min():.4f}")
    for name, r in (("random", full), ("near thresholds", edge)):
        dis = r["term_vm"] != r["term_gym"]
        print(f"termination ({name}): {int(r['term_gym'].sum())} gymnasium terminations, "
              f"{int(dis.sum())} disagreements, "
              f"{int((dis & ~r['near_threshold']).sum())} of them farther than 1/4096 "
              "from a threshold")
    from .cartpole import VMCartPoleEnv
    q = reset_states(VMCartPoleEnv(), args.resets, args.seed)
    vals = q.reshape(-1) / ONE
    d = ks_uniform(vals, -0.05, 0.05)
    chi, df = chi_square_bins(q.reshape(-1))
    print(f"resets: {args.resets} x 4 values in [{q.min()}, {q.max()}]/4096; KS D = {d:.5f} "
          f"(critical {ks_critical(len(vals)):.5f} at 0.001); chi-square {chi:.2f} "
          f"(df {df}, critical {CHI2_999[df]})")


if __name__ == "__main__":
    main()

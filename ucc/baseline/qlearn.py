"""Tabular Q-learning for CartPole: the paper's "CPU implementation", plus switches
that add the chip's constraints one at a time.

One weight update per environment step (the paper's budget unit).  The schedule
follows the chip's loop (T0..T8 of the paper): the environment steps with the action
chosen last loop; the episode score and epsilon = alpha are updated from the reward;
the next action is chosen from Q(s_{t+1}, .) *before* Q(s_t, a_t) is written (T2 vs.
T8); then Q(s_t, a_t) += U with U = alpha * (target - Q(s_t, a_t)) [/ 8].

Training runs gymnasium's own ``CartPoleEnv`` physics without the ``TimeLimit``
wrapper (``gymnasium.make("CartPole-v0")`` would truncate episodes at 200 steps, but
the paper stops training when an episode reaches a score of 500, which needs episodes
longer than 200).  Calling ``CartPoleEnv`` directly also skips the
``PassiveEnvChecker``/``OrderEnforcing`` wrappers (about 25% of the step cost); the
physics, the float32 observations and the seeded reset are gymnasium's.

Switches (the float64 CPU baseline is ``div8`` on, everything else off; see
docs/baseline.md for why the CPU baseline has the /8):

``div8``            U = alpha * TD_error / 8 (the chip's learning-rate scaling; on by
                    default, ``div8=False`` is plain Watkins Q-learning with alpha)
``clamp``           Q clamped to [-127, 126]; if both actions' Q of the state end at
                    126, the updated one stays 126 and the other becomes 125
``int_round``       None, "nearest", "floor" or "stochastic": integer Q; alpha in Q12
                    (round(alpha*4096)), gamma in Q12 (round(gamma*4096): 4055); every
                    product is shifted back with the chosen rounding ("stochastic": the
                    update U rounds up with the probability of its fraction, from a
                    generator of its own; gamma * max Q to nearest)
``fixed_cartpole``  train in the integer CartPole of ucc.fixedpoint.cartpole
``lcg``             the cc65 LCG (23-bit) for exploration, ties and resets instead of
                    numpy's PCG64 generator

The paper's schedule, as candidate causes of a difference from its numbers (issue 15,
docs/reproduction.md), each switchable alone:

``epsilon_score``   "running" (the default: epsilon = alpha from the current episode's
                    score so far, recomputed every step, as the chip's Rc does) or
                    "last" (from the last finished episode's score, constant within an
                    episode; 0 before the first failure)
``early_stop``      True (the default): training ends when an episode's score reaches
                    ``early_stop_score``; False: it runs the whole budget
``resets``          "gym" (the default: gymnasium's uniform draws on [-0.05, 0.05]) or
                    "chip": the on-chip CartPole's reset, floor(409 X / 2^23) - 204 in
                    Q12 from its LCG (uniform on -204..204 / 4096, +-0.0498), in the
                    float environment
"""
from __future__ import annotations

import math
import time
from bisect import bisect_right
from dataclasses import asdict, dataclass, field

import numpy as np

from ucc.fixedpoint.lcg import LCG, M as LCG_M, seeds_from

from .. import discretization as D
from ..policyfile import Policy

# ---------------------------------------------------------------- discretisation
# 6 pole-angle bins x 12 angular-velocity bins, named in ucc.discretization:
# ``tuned`` (the default here: numpy.digitize over the edges below, which a sweep may
# change) and ``paper`` (the paper's source's round() bucketing, fixed edges).
#
# tuned theta: six equal bins over the admissible range |theta| <= 0.2095 rad (the
#   failure threshold); the 5 interior edges are linspace(-0.2095, 0.2095, 7)[1:-1] =
#   +-0.1397, +-0.0698, 0.  Every bin is reachable and the bin boundary at 0 separates
#   "leaning left" from "leaning right", which is what the policy must know first.
# tuned theta_dot: twelve bins, 11 edges linspace(-L, L, 11): ten equal inner bins over
#   [-L, L] and two open outer bins.  L was chosen from a small sweep (see
#   docs/baseline.md, "Choice of the bin edges") on seeds disjoint from the measurement.
THETA_LIMIT = D.THETA_LIMIT
DEFAULT_THETA_EDGES = list(D.TUNED.theta.edges)
DEFAULT_THETA_DOT_L = 0.5


def theta_dot_edges(L: float) -> list[float]:
    return list(D.tuned_theta_dot_edges(L))


DEFAULT_THETA_DOT_EDGES = theta_dot_edges(DEFAULT_THETA_DOT_L)


def state_index(theta: float, theta_dot: float, e_th, e_thd) -> int:
    """``digitize(theta) * 12 + digitize(theta_dot)`` (bisect_right == numpy.digitize
    with right=False for increasing edges)."""
    return bisect_right(e_th, theta) * (len(e_thd) + 1) + bisect_right(e_thd, theta_dot)


# rate(score) is 0.1 from this score on (log10((198 + 1) / 25) > 0.9)
RATE_FLOOR_SCORE = 198


def rate(score: int) -> float:
    """epsilon = alpha = max(0.1, min(1, 1 - log10((score + 1) / 25))) (paper Eq. 7)."""
    return max(0.1, min(1.0, 1.0 - math.log10((score + 1) / 25.0)))


Q12 = 4096
EPSILON_SCORES = ("running", "last")
INT_ROUNDS = ("nearest", "floor", "stochastic")
RESETS = ("gym", "chip")


@dataclass
class Config:
    updates: int = 50_000
    theta_edges: list[float] = field(default_factory=lambda: list(DEFAULT_THETA_EDGES))
    theta_dot_edges: list[float] = field(default_factory=lambda: list(DEFAULT_THETA_DOT_EDGES))
    gamma: float = 0.99
    reward: int = 8
    q_init: int = -127
    early_stop_score: int = 500
    div8: bool = True
    clamp: bool = False
    int_round: str | None = None          # None | "nearest" | "floor"
    fixed_cartpole: bool = False
    lcg: bool = False
    discretization: str = "tuned"           # ucc.discretization: tuned | paper
    epsilon_score: str = "running"          # running | last
    early_stop: bool = True
    resets: str = "gym"                     # gym | chip

    def __post_init__(self):
        if self.epsilon_score not in EPSILON_SCORES:
            raise ValueError(f"epsilon_score must be one of {', '.join(EPSILON_SCORES)}, "
                             f"not {self.epsilon_score!r}")
        if self.resets not in RESETS:
            raise ValueError(f"resets must be one of {', '.join(RESETS)}, not "
                             f"{self.resets!r}")
        d = D.get(self.discretization)
        if (self.theta_edges == DEFAULT_THETA_EDGES
                and self.theta_dot_edges == DEFAULT_THETA_DOT_EDGES):
            self.theta_edges, self.theta_dot_edges = d.edges     # the discretization's own

    def bins(self) -> D.Discretization:
        """The discretization trained with: tuned over these edges, or paper."""
        d = D.get(self.discretization)
        if d.theta.kind == "digitize":
            return d.with_edges(self.theta_edges, self.theta_dot_edges)
        if [list(self.theta_edges), list(self.theta_dot_edges)] != d.edges:
            raise ValueError(f"the {d.name!r} discretization has fixed edges; set edges "
                             f"only with 'tuned'")
        return d

    def switches(self) -> dict:
        return {"div8": self.div8, "clamp": self.clamp, "int_round": self.int_round,
                "fixed_cartpole": self.fixed_cartpole, "lcg": self.lcg,
                "epsilon_score": self.epsilon_score, "early_stop": self.early_stop,
                "resets": self.resets}

    def label(self) -> str:
        """Name relative to the baseline (float64 with div8, the paper's schedule)."""
        sw = self.switches()
        on = ["no-div8"] if not sw.pop("div8") else []
        on += [] if sw.pop("early_stop") else ["no-early-stop"]
        on += [f"epsilon_{sw.pop('epsilon_score')}"] if sw["epsilon_score"] != "running" else []
        on += [f"resets_{sw.pop('resets')}"] if sw["resets"] != "gym" else []
        on += [k if v is True else f"int_{v}" for k, v in sw.items()
               if v and k not in ("epsilon_score", "resets")]
        return "+".join(on) or "float"


@dataclass
class Result:
    q: list[list]                 # q[action][state]
    updates: int                  # weight updates done
    early_stop: bool              # an episode reached early_stop_score
    episodes: int
    best_score: int
    seconds: float
    config: Config
    seed: int

    def policy(self) -> Policy:
        c = self.config
        return Policy(edges=[list(c.theta_edges), list(c.theta_dot_edges)],
                      q=[list(r) for r in self.q], discretization=c.discretization,
                      meta={"platform": "cpu-float64" if not (c.int_round or c.clamp
                                                              or c.fixed_cartpole or c.lcg)
                      else "cpu-emulated-chip-constraints",
                            "trainer": "ucc.baseline.qlearn", "seed": self.seed,
                            "updates": self.updates, "budget": c.updates,
                            "early_stop": self.early_stop, "episodes": self.episodes,
                            "best_score": self.best_score, "switches": c.switches(),
                            "hyper": {"gamma": c.gamma, "reward": c.reward,
                                      "q_init": c.q_init,
                                      "early_stop_score": c.early_stop_score}})


# ---------------------------------------------------------------- environments
class _FloatEnv:
    """gymnasium's CartPoleEnv (float64 physics, float32 observations), no TimeLimit."""

    def __init__(self, seed: int, reset_lcg: LCG | None, chip_resets: bool = False):
        from gymnasium.envs.classic_control.cartpole import CartPoleEnv
        self.env = CartPoleEnv()
        self.env.reset(seed=seed)
        self.reset_lcg = reset_lcg
        self.chip_resets = chip_resets

    def reset(self):
        obs, _ = self.env.reset()
        if self.reset_lcg is not None:
            g = self.reset_lcg
            if self.chip_resets:       # cartpole.uc's reset_value, as a float
                self.env.state = np.array([((409 * g.next()) >> 23) - 204
                                           for _ in range(4)], dtype=float) / Q12
            else:
                self.env.state = np.array([-0.05 + 0.1 * g.random() for _ in range(4)])
            obs = np.array(self.env.state, dtype=np.float32)
        return float(obs[2]), float(obs[3])

    def step(self, a):
        obs, _, term, _, _ = self.env.step(a)
        return float(obs[2]), float(obs[3]), term


class _FixedEnv:
    """The integer CartPole of ucc.fixedpoint.cartpole; observations are int / 4096."""

    def __init__(self, seed: int, reset_lcg: LCG | None):
        from ucc.fixedpoint import cartpole as fc
        self.fc = fc
        self.rng = np.random.default_rng(seed)
        self.reset_lcg = reset_lcg
        self.s = None

    def reset(self):
        if self.reset_lcg is not None:
            self.s = self.fc.reset(self.reset_lcg)
        else:   # numpy's uniform draw, rounded to Q12
            self.s = tuple(int(round(v * 4096)) for v in self.rng.uniform(-0.05, 0.05, 4))
        return self.s[2] / 4096.0, self.s[3] / 4096.0

    def step(self, a):
        self.s, term = self.fc.step(self.s, a)
        return self.s[2] / 4096.0, self.s[3] / 4096.0, term


# ---------------------------------------------------------------- training
def rate_table(cfg: Config) -> list[float]:
    """rate(k) for every score k training can look up (the last entry for any above)."""
    return [rate(k) for k in range(max(cfg.early_stop_score, RATE_FLOOR_SCORE) + 2)]


def train(cfg: Config, seed: int) -> Result:
    t0 = time.perf_counter()
    ss = np.random.SeedSequence(seed)
    env_seed, rng_seed = (int(v) for v in ss.generate_state(2, dtype=np.uint32))
    if cfg.lcg:
        s_reset, s_explore, s_tie = seeds_from(seed, 3)
        reset_lcg, ex_lcg, tie_lcg = LCG(s_reset), LCG(s_explore), LCG(s_tie)
    else:
        reset_lcg = ex_lcg = tie_lcg = None
    chip_resets = cfg.resets == "chip"
    if chip_resets and reset_lcg is None:
        reset_lcg = LCG(seeds_from(seed, 1)[0])
    rng = np.random.default_rng(rng_seed)
    if cfg.fixed_cartpole:
        env = _FixedEnv(env_seed, reset_lcg)          # its LCG resets are the chip's
    else:
        env = _FloatEnv(env_seed, reset_lcg, chip_resets)

    bins = cfg.bins()
    state = bins.state
    n_states = bins.theta.n * bins.theta_dot.n
    integer = cfg.int_round is not None
    if integer and cfg.int_round not in INT_ROUNDS:
        raise ValueError(f"int_round must be None or one of {', '.join(INT_ROUNDS)}, not "
                         f"{cfg.int_round!r}")
    q0 = [int(cfg.q_init) if integer else float(cfg.q_init)] * n_states
    Q = [list(q0), list(q0)]
    R = cfg.reward
    gamma = cfg.gamma
    rates = rate_table(cfg)
    alpha_q = [round(r * Q12) for r in rates]
    gamma_q12 = round(cfg.gamma * Q12)           # 4055 for the paper's 0.99
    u_shift = 12 + (3 if cfg.div8 else 0)
    stochastic = cfg.int_round == "stochastic"
    nearest = cfg.int_round == "nearest" or stochastic      # gamma * max Q: to nearest
    clamp = cfg.clamp
    import random
    round_bits = random.Random(seed * 2 + 1).getrandbits      # the update's rounding

    def rnd(v, n):
        return (v + (1 << (n - 1))) >> n if nearest else v >> n

    def rnd_update(v, n):
        """U's rounding: stochastic (up with probability frac(v / 2^n)) or rnd."""
        return (v + round_bits(n)) >> n if stochastic else rnd(v, n)

    def uniform():
        return ex_lcg.next() / LCG_M if ex_lcg is not None else rng.random()

    def coin():
        return tie_lcg.bit() if tie_lcg is not None else int(rng.random() < 0.5)

    def explore_bit():
        return ex_lcg.bit() if ex_lcg is not None else int(rng.random() < 0.5)

    def choose(s, eps):
        if uniform() < eps:
            return explore_bit()
        q0_, q1_ = Q[0][s], Q[1][s]
        if q0_ == q1_:
            return coin()
        return 0 if q0_ > q1_ else 1

    from_last = cfg.epsilon_score == "last"
    th, thd = env.reset()
    s = state(th, thd)
    score = 0
    last = 0                                      # the last finished episode's score
    a = choose(s, rates[0])
    episodes, best = 1, 0
    early = False
    done_updates = 0
    for _ in range(cfg.updates):
        th, thd, term = env.step(a)
        if term:
            r = -R
            th, thd = env.reset()
        else:
            r = R
            score += 1
        if from_last:
            if term:
                last = score
            k = last if last < len(rates) else len(rates) - 1
            eps = rates[k]
        else:
            k = score if score < len(rates) else len(rates) - 1
            eps = rates[0] if term else rates[k]
        s2 = state(th, thd)
        a2 = choose(s2, eps)                      # T2: action from Q(s_{t+1}) before T8
        q_sa = Q[a][s]
        if integer:
            if term:
                target = r
            else:
                m = Q[0][s2] if Q[0][s2] >= Q[1][s2] else Q[1][s2]
                target = r + rnd(gamma_q12 * m, 12)
            new = q_sa + rnd_update(alpha_q[k] * (target - q_sa), u_shift)
        else:
            if term:
                target = r
            else:
                m = Q[0][s2] if Q[0][s2] >= Q[1][s2] else Q[1][s2]
                target = r + gamma * m
            u = rates[k] * (target - q_sa)
            new = q_sa + (u / 8.0 if cfg.div8 else u)
        if clamp:
            new = -127 if new < -127 else 126 if new > 126 else new
            if new == 126 and Q[1 - a][s] == 126:  # the paper's tie fix at the top
                Q[1 - a][s] = 125
        Q[a][s] = new
        done_updates += 1
        if score > best:
            best = score
        if cfg.early_stop and score >= cfg.early_stop_score:
            early = True
            break
        if term:
            score = 0
            episodes += 1
        s, a = s2, a2
    return Result(q=Q, updates=done_updates, early_stop=early, episodes=episodes,
                  best_score=best, seconds=time.perf_counter() - t0, config=cfg, seed=seed)


def config_dict(cfg: Config) -> dict:
    return asdict(cfg)

"""The CartPole discretizations, as named data: one definition of the 6 x 12 states
used by the CPU baseline (float observations), the evaluation in gymnasium, and the
VM's input layer (its Q12 thresholds are generated from here by
``programs/make_qlearn.py``).  docs/baseline.md, "Discretizations".

``paper``  the bucketing of the source the paper takes its epsilon/alpha schedule
           from (Muetsch 2020): per feature
           ``min(n - 1, max(0, int(round((n - 1) * ((v - lo) / (hi - lo))))))``
           over theta in +-0.41887903 rad (gymnasium's observation bound, float32:
           twice the failure angle) and theta_dot in +-radians(50), n = 6 and 12.
           Python's round() rounds half to even, so a value exactly on the boundary
           of bins k and k+1 falls into the even one; only the four middle theta
           bins are reachable (|theta| > 0.2095 fails).  The equivalent digitize
           edges are the midpoints lo + (k + 1/2) (hi - lo) / (n - 1).
``tuned``  the edges chosen for this project on the float baseline (six equal theta
           bins over +-0.2095, theta_dot edges linspace(-0.5, 0.5, 11)), with
           ``numpy.digitize(v, edges)`` (right=False: a value on an edge falls into
           the upper bin).

Fixed point (the VM).  The VM's input layer sees its own Q12 integers x (4096 = 1.0)
and fires neuron (i, j) when ``th_lo <= x < th_hi`` and ``om_lo <= w < om_hi``: the bin
of x is the number of thresholds T_k with ``x >= T_k``, always ``>=``; which side a
value on a float edge falls is folded into T_k.

* ``paper``: T_k is the least integer x whose float bin ``bin(x / 4096)`` exceeds k
  (x / 4096 is exact in float64), so the VM's bin of its x is exactly the float
  definition applied to x / 4096, for every x (tested on every integer near every
  edge and on the VM's input layer).  Where an edge's Q12 value is an integer (the
  theta and theta_dot edges at 0) the tie rule decides: theta 0 -> bin 2 (even), so
  T = 1; theta_dot 0 -> bin 6 (even), so T = 0.
* ``tuned``: T_k = round(e_k * 4096) (the thresholds of every network and record
  before discretizations were named, kept so that record is reproducible): the VM's
  bin of x is ``digitize(x / 4096, T / 4096)``, i.e. digitize over the edges rounded
  to Q12 (at most half a step, 1/8192, from the float edges); the VM's policy files
  record those edges.
"""
from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass

import numpy as np

SCALE = 4096                    # Q12: the VM's fixed point (4096 = 1.0)
N_BINS = (6, 12)                # theta, theta_dot


@dataclass(frozen=True)
class Axis:
    """One feature's bucketing.  ``kind`` "round": the round() formula over [lo, hi]
    with ``n`` bins; "digitize": bisect_right over ``edges`` (numpy.digitize,
    right=False)."""
    kind: str
    n: int
    edges: tuple[float, ...]            # float digitize-equivalent edges (n - 1)
    lo: float = 0.0
    hi: float = 0.0

    def bin(self, v: float) -> int:
        """The single definition of a float value's bin."""
        if self.kind == "round":
            n1 = self.n - 1
            b = int(round(n1 * ((float(v) - self.lo) / (self.hi - self.lo))))
            return n1 if b > n1 else 0 if b < 0 else b
        return bisect_right(self.edges, v)

    def thresholds(self, scale: int = SCALE) -> list[int]:
        """The VM's integer thresholds T_k (k = 0 .. n-2): the bin of a fixed-point x
        is ``sum(x >= T_k)``."""
        if self.kind == "digitize":
            return [int(round(e * scale)) for e in self.edges]
        out = []
        for k, e in enumerate(self.edges):
            x = math.floor(e * scale) - 2
            while self.bin(x / scale) <= k:     # bin is monotone: the least x above k
                x += 1
            out.append(x)
        return out

    def bin_fixed(self, x: int, scale: int = SCALE) -> int:
        """The VM's bin of its fixed-point value x (what the input layer computes)."""
        return sum(1 for t in self.thresholds(scale) if x >= t)


@dataclass(frozen=True)
class Discretization:
    name: str
    theta: Axis
    theta_dot: Axis
    tie_rule: str
    summary: str

    @property
    def axes(self) -> tuple[Axis, Axis]:
        return (self.theta, self.theta_dot)

    @property
    def edges(self) -> list[list[float]]:
        """The digitize-equivalent float edges (what a ucc-policy/1 file records)."""
        return [list(self.theta.edges), list(self.theta_dot.edges)]

    def state(self, theta: float, theta_dot: float) -> int:
        """bin_theta * 12 + bin_theta_dot."""
        return self.theta.bin(theta) * self.theta_dot.n + self.theta_dot.bin(theta_dot)

    def with_edges(self, theta_edges, theta_dot_edges) -> "Discretization":
        """The same digitize rule over other edges (a sweep's, or a VM policy's Q12
        edges).  Only for digitize discretizations."""
        if self.theta.kind != "digitize":
            raise ValueError(f"the {self.name!r} discretization has fixed edges")
        te, de = tuple(float(v) for v in theta_edges), tuple(float(v) for v in theta_dot_edges)
        return Discretization(self.name, Axis("digitize", len(te) + 1, te),
                              Axis("digitize", len(de) + 1, de), self.tie_rule, self.summary)


def _round_axis(lo: float, hi: float, n: int) -> Axis:
    d = (hi - lo) / (n - 1)
    return Axis("round", n, tuple(lo + (k + 0.5) * d for k in range(n - 1)), lo, hi)


# gymnasium's CartPole observation bound of theta, as the source reads it
# (observation_space.high[2], a float32): 2 * 12 degrees in radians
THETA_BOUND = float(np.float32(2 * 12 * 2 * math.pi / 360))
THETA_DOT_BOUND = math.radians(50)

THETA_LIMIT = 0.2095
# six equal bins over |theta| <= 0.2095 rad (the failure angle), 6 digits
TUNED_THETA_EDGES = tuple(round(float(v), 6) for v in np.linspace(-THETA_LIMIT, THETA_LIMIT, 7)[1:-1])


def tuned_theta_dot_edges(L: float) -> tuple[float, ...]:
    """linspace(-L, L, 11), 6 digits: ten equal bins over [-L, L], two open ones."""
    return tuple(round(float(v), 6) for v in np.linspace(-L, L, 11))


PAPER = Discretization(
    "paper", _round_axis(-THETA_BOUND, THETA_BOUND, 6),
    _round_axis(-THETA_DOT_BOUND, THETA_DOT_BOUND, 12),
    "round half to even (a value on an edge falls into the even bin)",
    "round((n-1)(v-lo)/(hi-lo)), clipped; theta +-0.4189 rad, theta_dot +-radians(50) "
    "(Muetsch 2020)")
TUNED = Discretization(
    "tuned", Axis("digitize", 6, TUNED_THETA_EDGES),
    Axis("digitize", 12, tuned_theta_dot_edges(0.5)),
    "numpy.digitize, right=False (a value on an edge falls into the upper bin)",
    "six equal theta bins over +-0.2095 rad, theta_dot edges linspace(-0.5, 0.5, 11) "
    "(chosen on the float baseline)")

# beyond the paper (docs/beyond.md): the tuned theta bins, ten theta_dot bins over
# +-0.35 rad/s; chosen for qlearn-plus.yaml on seeds 10000.., not the measurement seeds
NARROW = Discretization(
    "narrow", TUNED.theta, Axis("digitize", 12, tuned_theta_dot_edges(0.35)), TUNED.tie_rule,
    "six equal theta bins over +-0.2095 rad, theta_dot edges linspace(-0.35, 0.35, 11) "
    "(qlearn-plus.yaml)")

DISCRETIZATIONS = {d.name: d for d in (PAPER, TUNED, NARROW)}
NAMES = tuple(DISCRETIZATIONS)
DEFAULT = "paper"


def get(name: str) -> Discretization:
    try:
        return DISCRETIZATIONS[name]
    except KeyError:
        raise ValueError(f"unknown discretization {name!r}; choose from "
                         f"{', '.join(NAMES)}") from None


def of_policy(policy) -> Discretization:
    """How a ucc-policy/1 file's states are binned: ``paper`` by its formula (the
    file's edges must be the paper's, to one Q12 step: a VM policy records its
    thresholds / 4096); ``tuned`` by digitize over the file's own edges."""
    d = get(policy.discretization)
    if d.theta.kind == "digitize":
        return d.with_edges(*policy.edges)
    for k, (have, want) in enumerate(zip(policy.edges, d.edges)):
        if len(have) != len(want) or any(abs(a - b) > 1.0 / SCALE
                                         for a, b in zip(have, want)):
            raise ValueError(f"edges[{k}] {have} are not the {d.name!r} discretization's "
                             f"{[round(v, 6) for v in want]}")
    return d

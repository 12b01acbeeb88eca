"""Max acceleration errors of the fixed-point CartPole (ucc.fixedpoint.cartpole).

    python benchmarks/cartpole_errors.py

Three references, on a dense grid (every Q12 theta in [-857, 857], theta_dot in
[-3, 3] rad/s in steps of 0.05, both actions) and on the states an epsilon-greedy
random-ish run actually visits:

* gymnasium's float64 formulas (sin, cos, division): the error the paper reports;
* the same formulas with the paper's sin/cos approximations but exact division and
  float arithmetic: the floor set by the approximations alone;
* the difference of the two: what the integer arithmetic adds.
"""
from __future__ import annotations

import math

import numpy as np

from ucc.fixedpoint import cartpole as fc
from ucc.fixedpoint.lcg import LCG

G, MP, L, M, PML = 9.8, 0.1, 0.5, 1.1, 0.05


def facc(t, td, f, sin_f, cos_f):
    s, c = sin_f(t), cos_f(t)
    temp = (f + PML * td ** 2 * s) / M
    ta = (G * s - c * temp) / (L * (4 / 3 - MP * c * c / M))
    return ta, temp - PML * ta * c / M


def psin(t):
    return 0.98214 * t


def pcos(t):
    return 1 - 0.00012052 * (t * 4096) ** 2 / 4096


def errors(states):
    w = np.zeros(6)
    for th, thd, a in states:
        r = fc.accelerations(th, thd, a)
        ta, xa = r["thetaacc"] / 65536, r["xacc"] / 65536
        t, td, f = th / 4096, thd / 4096, (10.0 if a else -10.0)
        g = facc(t, td, f, math.sin, math.cos)
        p = facc(t, td, f, psin, pcos)
        w = np.maximum(w, [abs(ta - g[0]), abs(xa - g[1]), abs(p[0] - g[0]), abs(p[1] - g[1]),
                           abs(ta - p[0]), abs(xa - p[1])])
    return w


def visited(n=200_000, seed=0):
    g = LCG(seed + 1)
    rng = np.random.default_rng(seed)
    st = fc.reset(g)
    out = []
    for _ in range(n):
        # a crude balancing policy with 30% random actions: long episodes, varied states
        a = int(st[3] > 0) if rng.random() > 0.3 else int(rng.integers(2))
        out.append((st[2], st[3], a))
        st, term = fc.step(st, a)
        if term:
            st = fc.reset(g)
    return out


def main():
    grid = [(th, int(round(td * 4096)), a) for th in range(-fc.TH_LIM, fc.TH_LIM + 1)
            for td in np.arange(-3.0, 3.0001, 0.05) for a in (0, 1)]
    hdr = ("thacc_vs_gym xacc_vs_gym | approx_only: thacc xacc | "
           "fixed_point_only: thacc xacc")
    print("paper budget: thacc 0.03632 rad/s^2, xacc 0.00166 m/s^2")
    print(hdr)
    for name, st in (("grid", grid), ("visited", visited())):
        w = errors(st)
        print(f"{name:8s} ({len(st)} states): " + " ".join(f"{v:.6f}" for v in w))


if __name__ == "__main__":
    main()

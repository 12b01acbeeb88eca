"""Hand-written ucc-policy/1 Q-tables (the fixtures of tests/envs/conftest.py and the
`ucc eval` tests build on them)."""
from __future__ import annotations

import numpy as np

TH_EDGES = [-0.1, -0.05, 0.0, 0.05, 0.1]
THD_EDGES = [-2.0, -1.5, -1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 1.5, 2.0]


def _centres(edges, outer):
    e = np.asarray(edges)
    return [e[0] - outer, *((e[1:] + e[:-1]) / 2), e[-1] + outer]


def falling_policy(k: float) -> dict:
    """Push the way the pole falls: right when k * theta + theta_dot > 0 at the bin
    centres (k = 0: the sign of theta_dot alone)."""
    q0, q1 = [], []
    for th in _centres(TH_EDGES, 0.05):
        for thd in _centres(THD_EDGES, 0.5):
            right = k * th + thd > 0
            q0.append(0 if right else 10)
            q1.append(10 if right else 0)
    return {"format": "ucc-policy/1", "features": ["theta", "theta_dot"],
            "edges": [TH_EDGES, THD_EDGES], "q": [q0, q1], "note": f"hand-written, k={k}"}

"""Host side of the Q-learning circuit: Q-tables in and out of the VM as policies
(``ucc run --save-policy`` / ``--policy``), training summaries and episode scores.

A network names its Q-table with a ``policy`` section (docs/network.md)::

    policy:
      connection: qtable            # the plastic (or static) 2 x 72 connection
      inputs: Ip                    # the one-hot input layer whose parameters hold ...
      edges: [th_lo, om_lo]         # ... the lower bin bounds of each feature
      scale: 4096                   # fixed point: 4096 = 1.0 (SI units: rad, rad/s)
      discretization: paper         # the name the policy files carry (default tuned)
      rate: Rc                      # optional: the rate calculator (score, turns)

The bin edges of the ``ucc-policy/1`` file are the distinct lower bounds (without the
open first bin's) divided by ``scale``: the edges of ``numpy.digitize`` on the VM's own
fixed-point values; ``discretization`` names the float bucketing they realise
(ucc.discretization: ``paper`` or ``tuned``).  The host reads the VM after a run; it does not
act between steps.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ucc.policyfile import OLD_DISCRETIZATION, FEATURES, Policy, PolicyError, read, write
from ucc.diag import error

from . import initexpr
from .program import resolve_register


def _section(net, where: str) -> dict:
    pol = net.policy
    if not pol:
        raise error("E1140", f"{where}: the network has no 'policy' section naming its "
                             f"Q-table", None, "add `policy: {connection: NAME, inputs: POP, "
                                                   "edges: [P1, P2], scale: 4096}`")
    for k in ("connection", "inputs", "edges"):
        if k not in pol:
            raise error("E1140", f"{where}: 'policy' needs the key '{k}' to export a policy")
    return pol


def _edges(net, pol: dict) -> list[list[float]]:
    pop = net.populations.get(pol["inputs"])
    if pop is None:
        raise error("E1140", f"policy.inputs: no population '{pol['inputs']}'")
    scale = float(pol.get("scale", 4096))
    lo_min = -(1 << (net.profile.state_bits - 1))
    out = []
    for pname in pol["edges"]:
        vals = param_values(pop, pname, net)
        out.append([v / scale for v in sorted(set(vals) - {lo_min})])
    return out


def param_values(pop, name: str, net) -> list[int]:
    """Per-neuron values of a parameter of a population (from its init spec)."""
    idx = resolve_register(pop.program, name, net.profile)
    init = pop.init.get(idx) if idx is not None else None
    if init is None:
        raise error("E1140", f"policy.edges: population '{pop.name}' sets no '{name}'")
    if init.kind == "list":
        return [int(v) for v in init.value]
    if init.kind == "scalar":
        return [int(init.value)] * pop.size
    return [int(v) for v in initexpr.evaluate(init.value, np.array([0]), pop.size,
                                              net.profile.state_bits)[0]]


def export_policies(sim, net, meta: dict) -> list[Policy]:
    """One ucc-policy/1 per agent from the Q-table connection after a run."""
    pol = _section(net, "--save-policy")
    W = sim.weights(pol["connection"])                 # (agents, 2, 72)
    edges = _edges(net, pol)
    n_states = (len(edges[0]) + 1) * (len(edges[1]) + 1)
    if W.shape[1] != 2 or W.shape[2] != n_states:
        raise error("E1140", f"--save-policy: connection '{pol['connection']}' is "
                             f"{W.shape[1]} x {W.shape[2]}; a policy over these edges needs "
                             f"2 x {n_states}")
    rate = pol.get("rate")
    out = []
    for a in range(sim.agents):
        m = dict(meta)
        m["seed"] = int(sim.seed) + a
        if rate:
            turns, score, stop = (_rate_reg(sim, rate, r, a)
                                  for r in ("turns", "score", "stop_score"))
            m["early_stop"] = score >= stop
            m["turns"] = turns
            m["updates"] = turns - 1 if m["early_stop"] else turns
        out.append(Policy(edges=edges, q=W[a].astype(int).tolist(), meta=m,
                          discretization=_discretization(pol)))
    return out


def _discretization(pol: dict) -> str:
    return str(pol.get("discretization", OLD_DISCRETIZATION))


def _rate_reg(sim, pop: str, reg: str, agent: int) -> int:
    try:
        return int(sim.get(pop, reg)[agent, 0])
    except KeyError:
        raise error("E1140", f"policy.rate: population '{pop}' has no register '{reg}' "
                             f"(the rate calculator's score, stop_score and turns)") from None


def save_policies(policies: list[Policy], path: str) -> list[str]:
    """One agent: ``path`` is the file.  Several: ``path`` is a folder that receives
    ``seed-<S>.json`` for each agent.  Files are written atomically."""
    p = Path(path)
    if len(policies) == 1 and not (p.exists() and p.is_dir()):
        _writable(p.parent if str(p.parent) else Path("."))
        write(p, policies[0])
        return [str(p)]
    if p.exists() and not p.is_dir():
        raise error("E1141", f"--save-policy {path}: with several agents this must be a "
                             f"folder, and a file of that name exists")
    p.mkdir(parents=True, exist_ok=True)
    _writable(p)
    names = []
    for pol in policies:
        f = p / f"seed-{pol.meta['seed']}.json"
        write(f, pol)
        names.append(str(f))
    return names


def check_target(path: str, agents: int) -> None:
    """Fail before a run when its policies could not be written afterwards."""
    p = Path(path)
    if agents == 1 and not (p.exists() and p.is_dir()):
        _writable(p.parent if str(p.parent) else Path("."))
    elif p.exists() and not p.is_dir():
        raise error("E1141", f"--save-policy {path}: with several agents this must be a "
                             f"folder, and a file of that name exists")
    else:
        q = p
        while not q.exists():
            q = q.parent
        _writable(q)


def _writable(d: Path) -> None:
    if not d.exists() or not os.access(d, os.W_OK):
        raise error("E1141", f"cannot write policies to '{d}': no such folder, or not "
                             f"writable")


def load_policy(sim, net, path: str) -> Policy:
    """Set the Q-table connection of every agent from a ucc-policy/1 file, after
    checking that its bin edges are the network's."""
    pol = _section(net, "--policy")
    try:
        policy = read(path)
    except PolicyError as e:
        raise error("E1142", str(e)) from None
    if policy.discretization != _discretization(pol):
        raise error("E1142", f"{path}: the policy's discretization is "
                             f"'{policy.discretization}', the network's "
                             f"'{_discretization(pol)}'", None,
                    "use the network of the policy's discretization (programs/qlearn-infer.yaml "
                    "is paper, programs/qlearn-tuned-infer.yaml tuned), or `ucc eval`")
    want = _edges(net, pol)
    # a float policy's edges are within one fixed-point step of the VM's thresholds
    # (paper: the thresholds are the least integers on the upper side of the float edges; tuned: the
    # float edges rounded to the nearest step)
    step = 1.0 / float(pol.get("scale", 4096))
    for k, (a, b) in enumerate(zip(policy.edges, want)):
        if len(a) != len(b) or any(abs(x - y) > step for x, y in zip(a, b)):
            raise error("E1142", f"{path}: the {FEATURES[k]} edges {a} are not the "
                                 f"network's {b}", None,
                        "the VM network discretises with its input layer's parameters; "
                        "play this policy with `ucc eval` in gymnasium instead")
    q = np.asarray(policy.q, dtype=float)
    lo, hi = net.profile.weight_range
    qi = np.rint(q).astype(np.int64)
    if np.any(qi != q) or qi.min() < lo or qi.max() > hi:
        raise error("E1142", f"{path}: Q-values must be integers in [{lo}, {hi}] to be "
                             f"weights of the {net.profile.name} profile")
    sim.set_weights(pol["connection"], qi)             # the same table for every agent
    return policy


def episode_scores(sim, net) -> list[str]:
    """Report the episode counter named by ``policy.score`` (inference networks)."""
    pop = net.policy["score"]
    eps = sim.get(pop, "episodes")[:, 0]
    tot = sim.get(pop, "total")[:, 0]
    lines = []
    for a in range(sim.agents):
        mean = tot[a] / eps[a] if eps[a] else float("nan")
        lines.append(f"agent {a} (seed {int(sim.seed) + a}): {int(eps[a])} episodes, "
                     f"mean score {mean:.2f}")
    if sim.agents > 1:
        means = tot / np.maximum(eps, 1)
        lines.append(f"mean over agents: {float(np.mean(means)):.2f}")
    return lines


def training_summary(sim, net) -> list[str]:
    """What a training run left in the VM: turns, early stops, Q-table entries learned."""
    pol = net.policy
    W = sim.weights(pol["connection"], agents=8)          # the agents shown
    init = _initial_weight(net, pol["connection"])
    lines = []
    rate = pol.get("rate")
    for a in range(min(sim.agents, 8)):
        learned = int((W[a] != init).sum())
        text = f"agent {a} (seed {int(sim.seed) + a}): {learned} of {W[a].size} Q-values learned"
        if rate:
            turns, score, stop = (_rate_reg(sim, rate, r, a)
                                  for r in ("turns", "score", "stop_score"))
            text += (f", {turns} turns, episode score {score}"
                     + (" (stopped early: the score reached "
                        f"{stop})" if score >= stop else ""))
        lines.append(text)
    if sim.agents > 8:
        lines.append(f"... and {sim.agents - 8} more agents")
    return lines


def _initial_weight(net, name):
    conn = next(c for c in net.connections if c.name == name)
    return conn.weights[conn.mask][0] if conn.mask.any() else 0

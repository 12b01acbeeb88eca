"""Generate programs/qlearn.yaml (training) and programs/qlearn-infer.yaml (inference)
from the paper's schedule, with their variants -exact and -fresh, for each
discretization of ucc.discretization: ``paper`` (qlearn*.yaml) and ``tuned``
(qlearn-tuned*.yaml).  The input layer's Q12 thresholds are the discretization's.

The nine-step loop T0..T8 of the paper (Methods, III-B).  A layer that is active at
T_k is gated by gate G_(k-1): G_j fires at T_j and its spike arrives one step later.
Run `python programs/make_qlearn.py` after editing; a test checks the YAML is current.
"""
from __future__ import annotations

import sys
from pathlib import Path

if __name__ == "__main__":          # the checkout's ucc, not an installed one
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ucc import discretization as D  # noqa: E402

FRAC = 12
LO, HI = -(1 << 23), (1 << 23) - 1
VARIANTS = {"": {}, "-exact": {"exact": True}, "-fresh": {"fresh": True}}
# beyond the paper (docs/beyond.md): qlearn-plus.yaml, the exact write with a reward of
# +-4 (the relay's weight), Q from 0, the update rounded stochastically, and the
# `narrow` discretization (theta_dot edges over +-0.35 rad/s; chosen on seeds 10000..,
# not the measurement seeds)
PLUS = {"reward": 4, "q_init": 0, "stochastic": True}        # with discretization narrow
# the paper's circuit with one part of its schedule switched, for the measured causes of
# docs/reproduction.md (paper discretization only): Rc's parameters, or Ra's and As's
# generator (the standard library's xorshift instead of the LCG)
SCHEDULE_VARIANTS = {"-eps-last": {"rate": {"from_last": 1}},
                     "-no-stop": {"rate": {"early_stop": 0}},
                     "-xorshift": {"rng": "xorshift"}}


def bins(axis):
    """[lo, hi) per bin of one feature in Q12: the discretization's thresholds."""
    e = axis.thresholds(1 << FRAC)
    return list(zip([LO] + e, e + [HI]))


def filename(disc: str, variant: str = "") -> str:
    """qlearn.yaml, qlearn-exact.yaml, ... for paper; qlearn-tuned.yaml, ... for tuned."""
    return "qlearn" + ("" if disc == "paper" else f"-{disc}") + variant + ".yaml"


def gate(k):
    """The gate whose spike makes a layer active at T_k."""
    return (k - 1) % 9


def flow(items):
    return "[" + ", ".join(str(x) for x in items) + "]"


def discretization_lines(d: D.Discretization) -> list[str]:
    return [f"# Discretization '{d.name}' (ucc.discretization, docs/baseline.md):",
            f"#   {d.summary};",
            f"#   {d.tie_rule}.",
            "# The input layer's Q12 thresholds T (a neuron's bin is [T_k, T_k+1)):",
            f"#   theta T: {d.theta.thresholds(1 << FRAC)}",
            f"#   theta_dot T: {d.theta_dot.thresholds(1 << FRAC)}"]


def main(out: Path, exact: bool = False, fresh: bool = False,
         discretization: str = "paper", variant: str = "", plus: dict | None = None) -> None:
    """exact: the output layer writes new Q-values exactly at T8 (qlearn-exact.yaml).
    fresh: Q(s_t, .) is read again at T1, after the previous turn's write, so the update
    starts from the current value (qlearn-fresh.yaml; O_R0 and O_R1 are not needed).
    variant: a name of SCHEDULE_VARIANTS: Rc's parameters set so.
    plus: the design of qlearn-plus.yaml (PLUS), with the exact write."""
    rate_params = SCHEDULE_VARIANTS.get(variant, {}).get("rate", {})
    plus = plus or {}
    reward = plus.get("reward", 8)
    q_init = plus.get("q_init", -127)
    stochastic = plus.get("stochastic", False)
    xorshift = SCHEDULE_VARIANTS.get(variant, {}).get("rng") == "xorshift"
    # xorshift's state must not be 0: seeds 1 .. 2^23 - 1
    ra_seed, as_seed = ((f'"(seed * {m} + {c}) % 8388607 + 1"' for m, c in
                         ((40503, 777), (69069, 4242))) if xorshift else
                        (f'"(seed * {m} + {c}) % 8388608"' for m, c in
                         ((40503, 777), (69069, 4242))))
    rng = "_xorshift" if xorshift else ""
    d = D.get(discretization)
    th, om = bins(d.theta), bins(d.theta_dot)
    cells = [(t, o) for t in th for o in om]          # index = bin_theta * 12 + bin_omega
    L = []
    w = L.append
    name = ("qlearn-plus.yaml" if plus else
            filename(discretization, variant or ("-fresh" if fresh else "-exact" if exact else "")))
    if plus:
        w(f"# {name}: beyond the paper (docs/beyond.md): the exact write, a reward of")
        w(f"# +-{reward} (the relay's weight, not 8: Q-values near {reward} / (1 - gamma) fit the")
        w(f"# 8-bit weights), Q from {q_init}, the update rounded stochastically")
        w(f"# (update_stochastic.uc), the '{d.name}' discretization.")
    elif variant == "-eps-last":
        w(f"# {name}: the paper's circuit with epsilon = alpha computed from the last")
        w("# finished episode's score instead of the current episode's score so far (Rc's")
        w("# from_last; docs/reproduction.md).")
    elif variant == "-xorshift":
        w(f"# {name}: the paper's circuit with a better generator for exploration and")
        w("# ties: Ra and As draw from the standard library's 24-bit xorshift instead of")
        w("# the cc65 LCG (CartPole's resets keep the LCG; docs/reproduction.md).")
    elif variant == "-no-stop":
        w(f"# {name}: the paper's circuit without its early stop: Rc never halts the")
        w("# gating chain, training runs the whole budget (docs/reproduction.md).")
    elif fresh:
        w(f"# {name}: the paper's circuit reading Q(s_t, .) afresh: S_t sends s_t to")
        w("# the input layer again at T8, so the output layer reads the Q-values at T1, after")
        w("# the previous turn's write, and O_t holds current values (docs/qlearn.md).")
    elif exact:
        w(f"# {name}: the paper's circuit with an exact Q-table write: the output")
        w("# layer writes the new Q-value itself at T8 instead of adding new - old to a")
        w("# weight that may have changed since old was read (docs/qlearn.md).")
    else:
        w(f"# {name}: the paper's on-chip Q-learning circuit (Fig. 3, Fig. 4), training.")
    w("# GENERATED by programs/make_qlearn.py from the T0..T8 schedule: edit that file.")
    for line in discretization_lines(d):
        w(line)
    w("#")
    w(f"#   ucc run programs/{name} --updates 50000 --seed 1 --save-policy p.json")
    w("description: on-chip tabular Q-learning of CartPole (train"
      + (", beyond the paper, docs/beyond.md)" if plus else
         ", fresh read)" if fresh else ", exact write)" if exact else
         ", epsilon from the last episode)" if variant == "-eps-last" else
         ", no early stop)" if variant == "-no-stop" else
         ", xorshift exploration)" if variant == "-xorshift" else ")"))
    w("steps: 450000                    # 50,000 turns of the nine-step loop (the paper's peak)")
    w("seed: 1")
    w("")
    w("populations:")
    pops = [
        ("G", "gate.uc", 9, {"init": {"kick": flow([0] * 8 + [1])}}),  # G8 first: T0 next
        ("Cp", "cartpole.uc", 1, {"init": {"seed": '"(seed * 2654435761 + 12345) % 8388608"'}}),
        ("Ip", "input.uc", 72, {"params": {
            "th_lo": flow([c[0][0] for c in cells]), "th_hi": flow([c[0][1] for c in cells]),
            "om_lo": flow([c[1][0] for c in cells]), "om_hi": flow([c[1][1] for c in cells])}}),
        ("Op", "output.uc", 2, {}),
        ("St1", "relay.uc", 2, {"params": {"order": 0}}),      # S_t+1
        ("St", "relay.uc", 2, {"params": {"order": 0}}),       # S_t
        ("Rc", "rate.uc", 1, {"params": rate_params} if rate_params else {}),
        ("Ra", f"random_action{rng}.uc", 1, {"init": {"seed": ra_seed}}),
        ("As", f"action_select{rng}.uc", 1, {"init": {"seed": as_seed}}),
        ("AR", "relay.uc", 1, {"params": {"order": 0}}),
        ("At", "relay.uc", 1, {"params": {"order": 0}}),
        ("Rw0", "relay.uc", 1, {"params": {"order": 0}}),
        ("Rw1", "relay.uc", 1, {"params": {"order": 0}}),
        ("Tg", "td_target.uc", 1, {}),
        ("OR0", "relay.uc", 2, {"params": {"order": 0}}),
        ("OR1", "relay.uc", 2, {"params": {"order": 0}}),
        ("Ot", "relay.uc", 2, {"params": {"order": 0}}),
        ("A0", "relay.uc", 1, {"params": {"order": 0}}),      # alpha_0
        ("A1", "relay.uc", 1, {"params": {"order": 0}}),      # alpha_1
        ("Up", "update_stochastic.uc" if stochastic else "update.uc", 2,
         {"params": {"me": flow([-1, 1])}} | ({"init": {"seed": '"(seed * 2246822519 + i * '
                                                        '3266489917) % 8388607 + 1"'}}
                                              if stochastic else {})),
        ("Wu", "weight_trace.uc", 2, {"params": {"me": flow([-1, 1])}
                                      | ({"exact": 1} if exact else {})}),
    ]
    if fresh:
        pops = [p for p in pops if p[0] not in ("OR0", "OR1")]
    # `# lint: allow` comments (docs/netlint.md) on the lines `ucc lint` points at: what
    # this circuit intends and the network lint cannot know, each with its reason
    allow = {"Cp": "W1605 W1606: restart, hold, x_out, x_dot_out are for ucc/envs"}
    if not exact:
        allow["Op"] = "W1605: g_write, arm are the exact write's (qlearn-exact.yaml)"
    for name, prog, size, extra in pops:
        w(f"  {name}:")
        w(f"    program: {prog}" + (f"    # lint: allow {allow[name]}" if name in allow else ""))
        w(f"    size: {size}")
        for section, vals in extra.items():
            w(f"    {section}:")
            for k, v in vals.items():
                w(f"      {k}: {v}")
    w("")
    w("connections:")

    def conn(src, dst, ctype, weight, pre=None, post=None, name=None, extra=(), comment=""):
        parts = [f"from: {src}", f"to: {dst}", f"type: {ctype}", f"weight: {weight}"]
        if pre is not None:
            parts.append(f"pre: {flow(pre)}")
        if post is not None:
            parts.append(f"post: {flow(post)}")
        if name:
            parts.insert(0, f"name: {name}")
        w(("  - {" + ", ".join(parts) + "}" if not extra else "  - " + parts[0])
          + (f"  # {comment}" if comment else ""))
        for e in extra:
            w(e)

    def gates(pop, port, *steps):
        for k in steps:
            conn("G.fire", f"{pop}.{port}", "dense", 1, pre=[gate(k)])

    w("  # the synfire gating chain: G0 -> G1 -> ... -> G8 -> G0; Rc halts it at G2")
    conn("G.fire", "G.prev", "ring", 1)
    conn("Rc.halt", "G.inhibit", "dense", -1, post=[2])
    w("  # gates: the layer on the right is active at the step named")
    gates("Cp", "gate", 0)
    gates("Ip", "gate", *((0, 1, 7) if fresh else (1, 7)))
    gates("Rc", "gate", 1)
    gates("Rw0", "store", 1), gates("Rw0", "emit", 1)
    gates("St1", "store", 1), gates("St1", "emit", 6)
    gates("Op", "g_emit", *((1, 2) if fresh else (2,))), gates("Op", "g_trace", 6)
    if exact:
        gates("Op", "g_write", 8)
    gates("Ra", "gate", 2)
    gates("Rw1", "store", 2), gates("Rw1", "emit", 2)
    gates("A0", "store", 2), gates("A0", "emit", 2)
    gates("As", "gate", 3)
    gates("Tg", "gate", 3)
    gates("A1", "store", 3), gates("A1", "emit", 3)
    if not fresh:
        gates("OR0", "store", 3), gates("OR0", "emit", 3)
    gates("At", "emit", 3), gates("At", "store", 4)
    gates("Ot", "emit", 3, 4), gates("Ot", "store", 2 if fresh else 5)
    if not fresh:
        gates("OR1", "store", 4), gates("OR1", "emit", 4)
    gates("AR", "store", 4), gates("AR", "emit", 8)
    gates("Up", "gate", 4)
    gates("Wu", "gate", 5)
    gates("St", "emit", *((6, 8) if fresh else (6,))), gates("St", "store", 7)
    w("  # T0: the CartPole neuron sends its state and reward")
    conn("Cp.theta_out", "Ip.theta", "dense", 1)
    conn("Cp.theta_dot_out", "Ip.omega", "dense", 1)
    conn("Cp.theta_out", "St1.value", "dense", 1, post=[0])
    conn("Cp.theta_dot_out", "St1.value", "dense", 1, post=[1])
    conn("Cp.reward_out", "Rc.reward", "dense", 1)
    conn("Cp.reward_out", "Rw0.value", "dense", 1)
    w("  # T1: the one-hot input reads the Q-table; Rc sends epsilon and alpha")
    w("  - name: qtable")
    w("    from: Ip.s")
    w("    to: Op.q                       # lint: allow W1602: Ip is one-hot: q is one weight")
    w("    type: dense")
    w(f"    weight: {q_init}" + ("                   # Table II: Q initialised to -127"
                              if q_init == -127 else ""))
    w("    learning:")
    w("      rule: [\"dt = 2*u0*y1 - u0*t\", \"dw = 2^-1*x0*t\"]")
    w("      rounding: nearest")
    conn("Rc.eps", "Ra.eps", "dense", 1)
    conn("Rc.alpha", "A0.value", "dense", 1)
    conn("Rw0.held_out", "Rw1.value", "dense", 1)
    w("  # T2: Q(s_t+1, a) to As, Tg and O_R0; reward x 8 to Tg; Ra may override As")
    conn("Op.qout", "As.qdiff", "dense", flow([[-1, 1]]))
    conn("Op.qout", "Tg.q0", "dense", 1, pre=[0])
    conn("Op.qout", "Tg.q1", "dense", 1, pre=[1])
    if fresh:
        conn("Op.qout", "Ot.value", "one_to_one", 1)     # T1: the fresh Q(s_t, .)
    else:
        conn("Op.qout", "OR0.value", "one_to_one", 1)
    conn("Rw1.held_out", "Tg.reward", "dense", reward)
    conn("Ra.action", "As.override", "dense", 1)
    conn("A0.held_out", "A1.value", "dense", 1)
    w("  # T3: the action to A_R and A_t; TD target, alpha, a_t and Q(s_t, a) to Up")
    conn("As.action", "AR.value", "dense", 1)
    conn("As.action", "At.value", "dense", 1)
    conn("At.held_out", "Up.action", "dense", 1)
    conn("Tg.target", "Up.target", "dense", 1)
    conn("A1.held_out", "Up.alpha", "dense", 1)
    conn("Ot.held_out", "Up.qold", "one_to_one", 1)
    if not fresh:
        conn("OR0.held_out", "OR1.value", "one_to_one", 1)
    w("  # T4: U to Wu (with Q(s_t, a): v_a = U_a + Q_a); O_R1 refreshes O_t")
    conn("Up.du", "Wu.v0", "dense", 1, pre=[0])
    conn("Up.du", "Wu.v1", "dense", 1, pre=[1])
    conn("Ot.held_out", "Wu.v0", "dense", 1, pre=[0])
    conn("Ot.held_out", "Wu.v1", "dense", 1, pre=[1])
    conn("Ot.held_out", "Wu.qold", "one_to_one", 1)
    if not fresh:
        conn("OR1.held_out", "Ot.value", "one_to_one", 1)
    w("  # T5: y1 = new - old to the output layer (its learning trace)")
    conn("Wu.y", "Op.y", "one_to_one", 1,
         comment="" if exact else "lint: allow W1602: |y| = |new - old| <= 34, as Wu's new "
                                  "is clamp(U + old) of the same old (|U| <= 33)")
    if exact:
        conn("Wu.arm", "Op.arm", "one_to_one", 1)
    w("  # T6: S_t+1 to S_t; S_t (the previous state) to the input layer")
    conn("St1.held_out", "St.value", "one_to_one", 1)
    conn("St.held_out", "Ip.theta", "dense", 1, pre=[0])
    conn("St.held_out", "Ip.omega", "dense", 1, pre=[1])
    w("  # T7: Ip sends s_t; T8: the learning engine writes Q(s_t, .); A_R to Cp")
    conn("AR.held_out", "Cp.action", "dense", 1)
    w("")
    w("gating:")
    w("  population: G")
    w("  period: 9")
    w("")
    w("policy:                          # what --save-policy exports (ucc-policy/1)")
    w("  connection: qtable")
    w("  inputs: Ip")
    w("  edges: [th_lo, om_lo]")
    w("  scale: 4096")
    w(f"  discretization: {d.name}")
    w("  rate: Rc")
    out.write_text("\n".join(L) + "\n")


def infer(out: Path, discretization: str = "paper") -> None:
    """The inference network: a ring of four gates, CartPole, the input and output
    layers with a fixed Q-table, action selection, and an episode counter that restarts
    CartPole at the time limit.  T0 Cp, T1 Ip and Ep (count), T2 Op, T3 As and Ep
    (restart, if due): As's action and Ep's restart arrive with the next T0."""
    d = D.get(discretization)
    th, om = bins(d.theta), bins(d.theta_dot)
    cells = [(t, o) for t in th for o in om]
    name = filename(discretization, "-infer")
    L = [
        f"# {name}: a fixed Q-table plays CartPole-v0 in the VM (greedy, ties at",
        "# random, episodes of at most 200 steps).  GENERATED by programs/make_qlearn.py.",
        *discretization_lines(d),
        "#",
        f"#   ucc run programs/{name} --policy p.json",
        "description: play a ucc-policy/1 Q-table in the VM CartPole (inference)",
        "steps: 80000                     # 20,000 turns of the four-step loop",
        "seed: 1",
        "",
        "populations:",
        "  G:",
        "    program: gate.uc    # lint: allow W1605: inhibit: no rate calculator halts the ring",
        "    size: 4",
        "    init:",
        "      kick: [0, 0, 0, 1]",
        "  Cp:",
        ("    program: cartpole.uc    # lint: allow W1605 W1606: hold, x_out, x_dot_out are "
         "for ucc/envs"),
        "    size: 1",
        "    init:",
        '      seed: "(seed * 2654435761 + 12345) % 8388608"',
        "  Ip:",
        "    program: input.uc",
        "    size: 72",
        "    params:",
        f"      th_lo: {flow([c[0][0] for c in cells])}",
        f"      th_hi: {flow([c[0][1] for c in cells])}",
        f"      om_lo: {flow([c[1][0] for c in cells])}",
        f"      om_hi: {flow([c[1][1] for c in cells])}",
        "  Op:",
        "    program: output.uc    # lint: allow W1605: g_trace, g_write, y, arm: no learning here",
        "    size: 2",
        "  As:",
        "    program: action_select.uc    # lint: allow W1605: override: greedy, no random action",
        "    size: 1",
        "    init:",
        '      seed: "(seed * 69069 + 4242) % 8388608"',
        "  Ep:",
        "    program: episode.uc",
        "    size: 1",
        "",
        "connections:",
        "  - {from: G.fire, to: G.prev, type: ring, weight: 1}",
        "  - {from: G.fire, to: Cp.gate, type: dense, weight: 1, pre: [3]}",
        "  - {from: G.fire, to: Ip.gate, type: dense, weight: 1, pre: [0]}",
        "  - {from: G.fire, to: Ep.count, type: dense, weight: 1, pre: [0]}",
        "  - {from: G.fire, to: Op.g_emit, type: dense, weight: 1, pre: [1]}",
        "  - {from: G.fire, to: As.gate, type: dense, weight: 1, pre: [2]}",
        "  - {from: G.fire, to: Ep.emit, type: dense, weight: 1, pre: [2]}",
        "  - {from: Cp.theta_out, to: Ip.theta, type: dense, weight: 1}",
        "  - {from: Cp.theta_dot_out, to: Ip.omega, type: dense, weight: 1}",
        "  - {from: Cp.reward_out, to: Ep.reward, type: dense, weight: 1}",
        ("  - {name: qtable, from: Ip.s, to: Op.q, type: dense, weight: -127}  "
         "# lint: allow W1602: Ip is one-hot: q is one weight"),
        "  - {from: Op.qout, to: As.qdiff, type: dense, weight: [[-1, 1]]}",
        "  - {from: As.action, to: Cp.action, type: dense, weight: 1}",
        "  - {from: Ep.restart, to: Cp.restart, type: dense, weight: 1}",
        "",
        "gating:",
        "  population: G",
        "  period: 4",
        "",
        "policy:                          # what --policy loads (ucc-policy/1)",
        "  connection: qtable",
        "  inputs: Ip",
        "  edges: [th_lo, om_lo]",
        "  scale: 4096",
        f"  discretization: {d.name}",
        "  score: Ep                      # episodes and total: the mean score",
    ]
    out.write_text("\n".join(L) + "\n")


if __name__ == "__main__":
    here = Path(__file__).parent
    for disc in ("paper", "tuned"):           # the circuit's families (narrow: plus only)
        for variant, kw in VARIANTS.items():
            main(here / filename(disc, variant), discretization=disc, **kw)
        infer(here / filename(disc, "-infer"), discretization=disc)
    for variant in SCHEDULE_VARIANTS:
        main(here / filename("paper", variant), variant=variant)
    main(here / "qlearn-plus.yaml", exact=True, discretization="narrow", plus=PLUS)

"""The per-opcode conformance cases of tests/conformance/<mnemonic>.json (written by the
independent oracle tests/conformance/gen.py) as VM networks: one population of one
neuron per case; after one step, check the registers, spikes, traces and overflow
events each case expects."""
from __future__ import annotations

import json
from pathlib import Path

from tests.support.vmbuild import P, add_pop, network, obj
from ucc.isa.table import MNEMONICS

CONF = Path(__file__).resolve().parents[1] / "conformance"
PORTS_IN = [f"in{k}" for k in range(P.input_ports)]
PORTS_OUT = [f"out{k}" for k in range(P.output_ports)]


def load(mn: str) -> dict:
    return json.loads((CONF / f"{mn}.json").read_text())


def add_case(net, name: str, mn: str, k: int, c: dict):
    """Case ``c`` (number ``k`` of mnemonic ``mn``) as population ``name``; its todo entry."""
    body = [tuple(ins) for ins in c["program"]]
    add_pop(net, name, obj(f"{mn}{k}", body, inputs=PORTS_IN, outputs=PORTS_OUT), 1)
    return (name, mn, k, c)


def opcode_network(mn: str, cases=None):
    """Every case of ``mn`` (or the first ``cases``) in one network: (net, todo)."""
    net = network()
    todo = [add_case(net, f"c{k}", mn, k, c) for k, c in enumerate(load(mn)["cases"][:cases])]
    return net, todo


def case_network(k: int):
    """Case ``k`` of every opcode in one network (one build for a C engine): (net, todo)."""
    net = network()
    todo = []
    for mn in MNEMONICS:
        cases = load(mn)["cases"]
        if k < len(cases):
            todo.append(add_case(net, f"{mn}_{k}", mn, k, cases[k]))
    return net, todo


def load_cases(sim, todo):
    """Set each case's registers and inputs in its population (name, mnemonic, case
    number, case), for every agent."""
    for name, mn, k, c in todo:
        for r, v in enumerate(c["regs"]):
            sim.set(name, f"r{r}", v)
        for p, v in enumerate(c["inputs"]):
            if v:
                sim.inject(name, f"in{p}", v)


def check(sim, todo):
    """Each case's expected registers, spikes, traces and overflow events (agent 0)."""
    for name, mn, k, c in todo:
        ps = sim.state.pops[name]
        where = f"{mn} case {k}: {c['program'][0]} regs={c['regs']}"
        assert ps.regs[:, 0, 0].tolist() == c["expect_regs"], where
        spikes = {str(p): int(ps.out[p, 0, 0]) for p in range(ps.out.shape[0])
                  if ps.sent[p, 0, 0]}
        assert spikes == c["expect_spikes"], where
        for t, y in c["expect_traces"].items():
            assert int(ps.traces[int(t) - 1, 0, 0]) == y, where
        assert int(ps.ovf.sum()) == c["overflow_events"], where


def run_and_check(sim, todo):
    """Load the cases (load_cases), run one step, and check them (check)."""
    load_cases(sim, todo)
    sim.step()
    check(sim, todo)

"""Hand-built objects and networks for VM tests (no front end needed), and runs of one
network on several engines (run_engines, run_network)."""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from ucc.backend.assemble import assemble
from ucc.ir import Label, LoweredProgram, MInstr, Port, Register
from ucc.profile import default_profile
from vm.program import load_program
from vm.spec import Connection, Init, Network, Population

P = default_profile()


def obj(name, body, regs=(), inputs=(), outputs=(), profile=P):
    """body: list of (mnemonic, *args) tuples or label strings ending with ':'."""
    lo, hi = profile.state_range
    items = []
    for b in body:
        if isinstance(b, str) and b.endswith(":"):
            items.append(Label(b[:-1]))
        else:
            items.append(MInstr(b[0], list(b[1:])))
    registers = []
    for k, r in enumerate(regs):
        if isinstance(r, str):
            r = (r, "state", 0)
        registers.append(Register(r[0], k, r[1], lo, hi, r[2]))
    prog = LoweredProgram(name, f"<{name}>", registers,
                          [Port(n, k, "in", lo, hi) for k, n in enumerate(inputs)],
                          [Port(n, k, "out", lo, hi) for k, n in enumerate(outputs)], items)
    return assemble(prog, profile)


def program(o, profile=P):
    return load_program(o, profile, f"<{o.name}>")


def network(profile=P, **kw) -> Network:
    return Network(file="<test>", profile=profile, **kw)


def add_pop(net, name, o, size, init=None):
    pop = Population(name, program(o, net.profile), size)
    for rname, v in (init or {}).items():
        idx = pop.program.reg_index[rname]
        if isinstance(v, str):
            from vm import initexpr
            pop.init[idx] = Init("expr", initexpr.compile_expr(v), v)
        elif isinstance(v, (list, tuple)):
            pop.init[idx] = Init("list", list(v))
        else:
            pop.init[idx] = Init("scalar", int(v))
    net.populations[name] = pop
    return pop


def connect(net, pre, pre_port, post, post_port, weights, mask=None, learning=None, name=None):
    a, b = net.populations[pre], net.populations[post]
    W = np.asarray(weights, dtype=np.int64)
    W = np.broadcast_to(W, (b.size, a.size)).copy() if W.ndim < 2 else W
    M = np.ones_like(W, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    W = np.where(M, W, 0)
    c = Connection(name or f"{pre}->{post}#{len(net.connections)}", pre,
                   a.program.outputs[pre_port], post, b.program.inputs[post_port], W, M,
                   learning)
    return net.add(c)


# ------------------------------------------------------------------ standard programs
def gate_obj():
    # a gate neuron: fires 1 when its input is nonzero or its kick register is set
    return obj("gate", [
        ("rdin", 1, 0), ("or", 1, 1, 0), ("bz", 1, "done"),
        ("ldi", 2, 1), ("send", 0, 2), ("ldi", 0, 0),
        "done:", ("end",)], regs=["kick", ("t", "temp", 0), ("one", "temp", 0)],
        inputs=["in"], outputs=["out"])


def relay_obj():
    # a relay: when gated, adds its data input to a counter and forwards the counter
    return obj("relay", [
        ("rdin", 1, 0), ("bz", 1, "done"),
        ("rdin", 2, 1), ("add", 0, 0, 2), ("addi", 0, 0, 1), ("send", 0, 0),
        "done:", ("end",)], regs=["value", ("g", "temp", 0), ("d", "temp", 0)],
        inputs=["gate", "data"], outputs=["out"])


def run_engines(net, steps, injections=None, strict=False, agents=2, seed=11,
                engines=("reference", "batched"), pop="X"):
    """Run ``net`` on each engine; per engine (snapshots after every step, fault key).
    ``injections[s]`` lists (port, values) injected into ``pop`` before step s."""
    from vm import Simulation, VMFault
    out = []
    for engine in engines:
        sim = Simulation(net, agents=agents, seed=seed, engine=engine, strict=strict)
        snaps, fault = [], None
        try:
            for s in range(steps):
                for port, vals in (injections[s] if injections else []):
                    sim.inject(pop, port, vals)
                sim.step()
                snaps.append(sim.snapshot())
        except VMFault as f:
            fault = f.key()
        out.append((snaps, fault))
    return out


ROOT = Path(__file__).resolve().parents[2]
NETWORKS = sorted(p.name for p in (ROOT / "programs").glob("*.yaml"))   # every network


def run_network(name, engine, agents, seed=5):
    """A network of programs/ on the reference and ``engine`` (run_engines' results):
    60 steps for the qlearn circuits, 40 for the others.  The reference's run is made
    once per network, agents and seed (for engine="reference": that run, twice)."""
    ref = _reference_run(name, agents, seed)
    return ref, ref if engine == "reference" else _network_run(name, engine, agents, seed)


def _network_run(name, engine, agents, seed):
    from vm import load_network
    net = load_network(str(ROOT / "programs" / name))
    steps = 60 if name.startswith("qlearn") else 40
    return run_engines(net, steps, agents=agents, seed=seed, engines=(engine,))[0]


@functools.cache
def _reference_run(name, agents, seed):
    return _network_run(name, "reference", agents, seed)


def lanes_available() -> bool:
    """Whether the lanes engine builds here (it needs a C++ compiler, `cc -x c++`)."""
    from tests.support.engines import available
    return available("lanes")

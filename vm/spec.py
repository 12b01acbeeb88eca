"""The loaded network: plain data that both engines and the host interface read.

A :class:`Network` is what ``vm.loader.load_network`` builds from a net.yaml (or what a
test builds directly with :func:`population` / :func:`connection`).  Weight matrices are
shaped (post, pre), like Lava's.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ucc.profile import Profile

from .program import Program
from .rule import Rule

MAX_STEPS = 1 << 48          # time steps of one run and the last step a network may name
                             # (about 9 years at a million steps a second; int64 in C)
MAX_INJECTS = 100_000        # entries of a network file's 'inject' list
MAX_AGENTS = 1 << 24         # agents of one run (the file's 'agents', --agents)


@dataclass
class Init:
    """An initial register value: a scalar, a per-neuron list, or a seed expression."""
    kind: str                      # "scalar" | "list" | "expr"
    value: object                  # int | list[int] | code object
    text: str = ""
    span: object = None            # ucc.diag.Span of the YAML value (for errors)
    key: str = ""                  # its key path


@dataclass
class Population:
    name: str
    program: Program
    size: int
    init: dict[int, Init] = field(default_factory=dict)     # register index -> Init


@dataclass(frozen=True)
class SpikeTrace:
    """A trace the learning engine keeps (docs/learning.md): it decays every step by
    ``decay`` / 2^12 (stochastically rounded) and rises by ``impulse`` on its neuron's
    spike, within [0, 2^trace_bits - 1].  ``tau`` is Lava's time constant it came from."""
    impulse: int
    tau: int
    decay: int                     # round(2^12 exp(-1/tau)); 0 for tau 0


@dataclass
class Learning:
    rules: list[Rule]              # applied in order: dt, then dd, then dw
    rounding: str = "nearest"      # "nearest" | "stochastic"
    tag_init: int = 0
    t_epoch: int = 1               # the rules apply at the last step of every epoch
    spike_traces: dict[str, SpikeTrace] = field(default_factory=dict)   # x1, x2, yK
    post_port: int | None = None   # the post program's output port whose sends are y0
    delay_init: int = 0

    def trace_kind(self, name: str) -> str:
        """How trace ``name`` gets its value: "spike" (an impulse on the pre- or post-
        synaptic neuron's spike, and a decay), or "program" (a yK the post neuron's
        program sets with ``trace``)."""
        return "spike" if name in self.spike_traces or name[0] == "x" else "program"

    def reads(self) -> set[str]:
        names: set[str] = set()
        for r in self.rules:
            names |= r.variables()
        return names

    @property
    def y_traces(self) -> list[str]:
        """The spike-driven post traces (yK) kept, in order."""
        return sorted(n for n in self.spike_traces if n[0] == "y")

    @property
    def plain(self) -> bool:
        """Rules that apply every step (t_epoch 1) and read no kept trace, no y0 and no
        delay: the form the engines' skipping learning stages handle."""
        return self.t_epoch == 1 and not self.spike_traces and not self.uses_delay and \
            "y0" not in self.reads()

    @property
    def uses_delay(self) -> bool:
        return any(r.target == "d" for r in self.rules) or "d" in self.reads()


@dataclass
class Connection:
    name: str
    pre: str
    pre_port: int
    post: str
    post_port: int
    weights: np.ndarray            # (post, pre) int64; 0 where there is no synapse
    mask: np.ndarray               # (post, pre) bool: which synapses exist
    learning: Learning | None = None
    index: int = 0                 # position in Network.connections (seeds the RNG)

    @property
    def plastic(self) -> bool:
        return self.learning is not None


@dataclass
class Gating:
    population: str
    period: int


@dataclass
class Probe:
    key: str                       # "POP.NAME"
    pop: str
    kind: str                      # "reg" | "out" | "in"
    index: int


@dataclass
class Inject:
    step: int
    pop: str
    port: int
    neurons: list[int] | None      # None = all
    value: int


@dataclass
class Network:
    file: str
    profile: Profile
    populations: dict[str, Population] = field(default_factory=dict)
    connections: list[Connection] = field(default_factory=list)
    gating: Gating | None = None
    probes: list[Probe] = field(default_factory=list)
    connection_probes: list = field(default_factory=list)   # vm.probes.ConnProbe
    injects: list[Inject] = field(default_factory=list)
    steps: int = 0
    seed: int = 0
    agents: int = 1
    policy: dict | None = None     # hook for --save-policy: {"connection": name, ...}

    def connection(self, name: str) -> Connection:
        for c in self.connections:
            if c.name == name:
                return c
        raise KeyError(name)

    def add(self, conn: Connection) -> Connection:
        conn.index = len(self.connections)
        self.connections.append(conn)
        return conn

    def neurons(self) -> int:
        return sum(p.size for p in self.populations.values())


def resolve_probe(net: Network, key: str) -> Probe:
    """'POP.NAME' -> Probe (register, then output port, then input port).  KeyError
    with a message if it does not resolve."""
    from .program import resolve_register
    from ucc.diag import did_you_mean
    pop, _, name = key.partition(".")
    if pop not in net.populations or not name:
        raise KeyError(f"unknown population in probe '{key}'"
                       + (" (" + did_you_mean(pop, net.populations) + ")"
                          if did_you_mean(pop, net.populations) else ""))
    prog = net.populations[pop].program
    r = resolve_register(prog, name, net.profile)
    if r is not None:
        return Probe(key, pop, "reg", r)
    if name in prog.outputs:
        return Probe(key, pop, "out", prog.outputs[name])
    if name in prog.inputs:
        return Probe(key, pop, "in", prog.inputs[name])
    known = list(prog.reg_index) + list(prog.outputs) + list(prog.inputs)
    note = did_you_mean(name, known)
    raise KeyError(f"population '{pop}' has no register or port '{name}'"
                   + (f" ({note})" if note else ""))

"""What a run needs, computed from the loaded network before anything is allocated or
generated (``ucc map`` prints it; :class:`vm.sim.Simulation` refuses a run that does not
fit the machine, E1134; ``ucc run`` says when a step will be slow).

The figures are the arrays :mod:`vm.state` allocates (int64 registers, accumulators and
spike buffers per neuron and agent; a static connection's weights once, a plastic one's
weights, tags and traces per agent), what each engine adds (docs/engines.md: the C
engines' synapse tables, the batched engine's float64 transpose, the lanes engine's
blocked copies, measured by ``python -m benchmarks.scaling``), the probes' records, and
the generated C: a linear model of its size fitted to the shipped networks and to
networks of 20-500 populations (within 25% on all of them), and of the C compiler's
time per byte on this kind of machine.
"""
from __future__ import annotations

import functools
import os
import resource
from dataclasses import dataclass, field

from .codegen.cgen import LITERAL_SYNAPSES
from .state import port_counts

I64 = 8

# bytes of generated source: constant, per population, per program word, per connection,
# per synapse of a small connection (literal tables), per injection entry
CODE_MODEL = {"compiled": (2300, 2120, 114, 810, 10, 20),
              "lanes": (11200, 4850, 220, 1240, 16.5, 21)}
# seconds the C compiler takes per byte of generated source (gcc -O2, 2.0 GHz; qlearn.yaml:
# 1.0 s for 171 kB of C, 2.8 s for 328 kB of C++ lanes)
COMPILE_SECONDS_PER_BYTE = {"compiled": 6.0e-6, "lanes": 8.5e-6}
LANE_BYTES = 4 * 16            # one int32 value in each of a block's 16 lanes
MACHINE_SHARE = 0.9            # a run may plan for this share of the machine's memory


@dataclass
class Cost:
    agents: int
    neurons: int = 0
    synapses: int = 0
    plastic_synapses: int = 0
    state_per_agent: int = 0          # bytes, neurons' arrays and plastic synapses
    shared: int = 0                   # bytes, static connections' weights and masks
    probes: int = 0                   # bytes, the probes' records of the run
    engine_extra: dict = field(default_factory=dict)    # engine -> bytes it adds
    code: dict = field(default_factory=dict)            # C engine -> source bytes
    parts: list = field(default_factory=list)           # (bytes, what) biggest first

    def total(self, engine: str = "compiled") -> int:
        return (self.state_per_agent * self.agents + self.shared + self.probes
                + self.engine_extra.get(engine, 0))

    def compile_seconds(self, engine: str) -> float:
        return self.code.get(engine, 0) * COMPILE_SECONDS_PER_BYTE.get(engine, 0.0)


def estimate(net, agents: int, steps: int = 0, probes=(), conn_probes=()) -> Cost:
    """The cost of running ``net`` with ``agents`` agents for ``steps`` steps with the
    given neuron and connection probes (vm.spec.Probe, vm.probes.ConnProbe)."""
    prof = net.profile
    c = Cost(agents)
    words = 0
    for name, pop in net.populations.items():
        pin, pout = port_counts(pop.program)
        N = pop.size
        traces = max(prof.traces, 1)
        per = (N * (I64 * (prof.registers + 3 * pin + 2 * pout + traces) + 2 * pout)
               + I64 * (prof.registers + pin + traces))      # overflow and clip counters
        c.neurons += N
        c.state_per_agent += per
        words += len(pop.program.obj.words)
        c.parts.append((per * agents, f"population '{name}' ({N:,} neurons)"))
    small = 0
    for conn in net.connections:
        Q, P = conn.weights.shape
        n = int(conn.mask.sum())
        c.synapses += n
        small += n if n <= LITERAL_SYNAPSES else 0
        what = f"connection '{conn.name}' ({P:,} x {Q:,}, {n:,} synapses)"
        if conn.plastic:
            c.plastic_synapses += n
            lr = conn.learning
            per = Q * P * I64 * (3 if lr.uses_delay else 2)
            per += sum((lr.t_epoch + 1) * (P if t[0] == "x" else Q) * I64
                       for t in lr.spike_traces) + (P + Q + 1) * I64
            c.state_per_agent += per
            c.parts.append((per * agents, what))
            shared = Q * P * (I64 + 1)
        else:
            shared = Q * P * (2 * I64 + 1)        # the network's weights, mask, State's W
            c.state_per_agent += I64                  # its clip counter
        c.shared += shared
        c.parts.append((shared, what))
        for e, b in _engine_bytes(conn, n).items():
            c.engine_extra[e] = c.engine_extra.get(e, 0) + b
    c.probes = probe_bytes(net, agents, steps, probes, conn_probes)
    if c.probes:
        c.parts.append((c.probes, f"the probes of {steps:,} steps"))
    c.parts.sort(key=lambda x: -x[0])
    listed = sum(len(inj.neurons or ()) for inj in net.injects)     # literals, ~4 bytes
    for e, (k0, kp, kw, kc, ks, ki) in CODE_MODEL.items():
        c.code[e] = int(k0 + kp * len(net.populations) + kw * words
                        + kc * len(net.connections) + ks * small + ki * len(net.injects)
                        + 4 * listed)
    return c


def probe_bytes(net, agents: int, steps: int, probes=(), conn_probes=(), start: int = 0
                ) -> int:
    """The memory the probes' records of ``steps`` steps from step ``start`` take: neuron
    probes (int32 per step, agent and neuron) and connection probes (each sample in the
    narrowest integer type of its variable, and its step number)."""
    total = 0
    for p in probes:
        total += steps * agents * net.populations[p.pop].size * 4
    for p in conn_probes:
        n = (start + steps) // p.every - start // p.every
        total += n * (p.sample_bytes(net, agents) + 8)
    return total


def _engine_bytes(conn, n: int) -> dict[str, int]:
    """What each engine holds of a connection of ``n`` synapses beyond the State: the
    batched engine a static one's float64 transpose (every slot of the matrix); the C
    engines int32 synapse tables (ptr, post, flat; sj, si when plastic) unless they are
    literals of the code; the lanes engine, for a plastic one, its weights and tags in
    the 16 lanes of each worker's block."""
    Q, P = conn.weights.shape
    tables = 4 * (P + 1 + 2 * n + (2 * n if conn.plastic else 0)) \
        if n > LITERAL_SYNAPSES else 0
    lanes = tables + (2 * LANE_BYTES * n * worker_threads() if conn.plastic else 0)
    return {"reference": 0, "batched": 0 if conn.plastic else 8 * Q * P,
            "compiled": tables, "lanes": lanes}


def worker_threads() -> int:
    """The threads the C engines run agents on: ``$UCC_THREADS``, else this process's
    cores."""
    v = os.environ.get("UCC_THREADS")
    if v and v.isdigit():
        return max(1, int(v))
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else os.cpu_count() or 1)


def machine_memory() -> tuple[int, str]:
    """The memory a process may use here and where the figure comes from: the smallest
    of physical memory, the cgroup's limit and the address-space and data limits (the
    last two read at each call: a process may lower them)."""
    found = list(_fixed_limits())
    for lim, what in ((resource.RLIMIT_AS, "ulimit -v"), (resource.RLIMIT_DATA, "ulimit -d")):
        soft = resource.getrlimit(lim)[0]
        if soft != resource.RLIM_INFINITY:
            found.append((soft, what))
    return min(found) if found else (1 << 62, "no limit found")


@functools.lru_cache(maxsize=None)
def _fixed_limits() -> tuple[tuple[int, str], ...]:
    """Physical memory and the cgroup's limit, read once per process (Simulation.run
    checks its probes against the machine on every call)."""
    found = []
    try:
        found.append((os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"),
                      "physical memory"))
    except (ValueError, OSError, AttributeError):
        pass
    limit = cgroup_limit()
    if limit is not None:
        found.append((limit, "the cgroup's memory limit"))
    return tuple(found)


def cgroup_limit(proc: str = "/proc/self/cgroup", sys_root: str = "/sys/fs/cgroup"
                 ) -> int | None:
    """The smallest memory limit of this process's cgroup and the cgroups above it
    (cgroup v2 ``memory.max``, v1 ``memory.limit_in_bytes``), or None."""
    from pathlib import Path
    try:
        lines = Path(proc).read_text().splitlines()
    except OSError:
        return None
    limits = []
    for line in lines:
        hier, _, rest = line.partition(":")
        controllers, _, path = rest.partition(":")
        if hier == "0" and controllers == "":
            root, name = Path(sys_root), "memory.max"
        elif "memory" in controllers.split(","):
            root, name = Path(sys_root) / "memory", "memory.limit_in_bytes"
        else:
            continue
        here = root / path.lstrip("/")
        while True:
            try:
                v = (here / name).read_text().strip()
                if v.isdigit() and int(v) < 1 << 60:
                    limits.append(int(v))
            except OSError:
                pass
            if here == root or root not in here.parents:
                break
            here = here.parent
    return min(limits) if limits else None


def gib(n: int) -> str:
    """A byte count as people read it (GiB, MiB, kB or B)."""
    if n >= 2**30:
        return f"{n / 2**30:.2f} GiB"
    if n >= 2**20:
        return f"{n / 2**20:,.1f} MiB"
    return f"{n / 1e3:,.1f} kB" if n >= 1000 else f"{n} B"

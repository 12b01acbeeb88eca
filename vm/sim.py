"""The host interface: build a run, poke and read state, step, collect probes.

    net = load_network("programs/ring_relay.yaml")
    sim = Simulation(net, agents=100, seed=7, engine="batched")
    sim.set("G", "kick", [1, 0, 0, 0, 0, 0, 0, 0, 0])
    sim.inject("R", "gate", 5, neurons=[0])
    sim.run(90)
    sim.get("R", "value")          # (agents, neurons) int64
    sim.probe_arrays()["R.value"]  # (steps, agents, neurons)

Connection probes (vm.probes: ``Simulation(probes=["qtable.w@10"])``) run the engine in
chunks that end at each sampled step and read the probed arrays of the State between
chunks (the C engines work on the State's own arrays, so they are current after every
call): the same steps as one call, so the same values on every engine.
"""
from __future__ import annotations

import numpy as np

from .cost import MACHINE_SHARE, estimate, gib, machine_memory, probe_bytes
from .engines import ENGINES, NEEDS_COMPILER
from .engines.compiled import CompilerUnavailable, SlowBuild
from .probes import VARS, ConnProbe, connection_probe, resolve
from .program import resolve_register
from .spec import MAX_STEPS, Network, Probe, resolve_probe
from .state import State




AUTO_BUILD_SECONDS = 10.0   # engine="auto" skips a C engine whose build would take longer
                            # (vm.cost's estimate from the generated source), unless cached
MAX_PROBE_BYTES = 8 << 30    # Simulation.probe_limit: what the probes of one run() may hold
LANES_MIN_AGENTS = 2         # from here on, agents in SIMD lanes beat one agent at a time
                             # (qlearn-infer.yaml, no learning: compiled is faster at 1)
LANES_MIN_EVERY = 32         # connection probes sampled more often than this: compiled first
                             # (each sample ends a lanes call, whose gather and scatter cost
                             # ~2-10 ms at 100 agents; qlearn.yaml: compiled wins at @9,
                             # lanes from about @40)


# how much slower an engine runs the paper's circuit than the one auto prefers (docs/
# engines.md, benchmarks.speed: batched about 3,100x below lanes for one agent)
SLOWER = {("lanes", "compiled"): "up to about 2x", ("lanes", "batched"): "100 to 3,000 times",
          ("compiled", "batched"): "100 to 3,000 times"}


def fallback_note(sim) -> str | None:
    """One line for the user when ``engine="auto"`` could not build the engine it
    prefers: which engine runs instead, why (the compiler's first error line), and the
    expected slowdown; None when nothing fell back."""
    if not sim.fallbacks:
        return None
    first, why = sim.fallbacks[0]
    slower = SLOWER.get((first, sim.engine.name), "slower")
    if first in sim.slow_builds:
        return (f"note: the {first} engine would take long to build for this network ({why}); "
                f"running on the {sim.engine.name} engine instead, {slower} slower (ucc run "
                f"--engine {first} builds it, once: the build is cached)")
    lines = [x for x in why.splitlines() if x.strip()]
    reason = next((x.strip() for x in lines[1:] if "error" in x), lines[0] if lines else "")
    if len(reason) > 160:
        reason = reason[:157] + "..."
    return (f"note: the {first} engine cannot be built here ({reason}); running on the "
            f"{sim.engine.name} engine instead, {slower} slower (ucc run --engine "
            f"{sim.engine.name} says this is intended)")


def auto_engines(agents: int, trace=None, probes: bool = False,
                 plastic: bool = False, sample_every: int | None = None) -> list[str]:
    """The engines ``engine="auto"`` tries, fastest first (docs/engines.md: all agree bit
    for bit): lanes for many agents, with probes (it records them in C; the compiled
    engine steps one call per step then) or with learning (its learning stage, measured
    faster even for one agent), compiled, then batched where no compiler works.  With
    connection probes sampled every ``sample_every`` < LANES_MIN_EVERY steps and no
    neuron probes, compiled comes first (a call per sample costs lanes more)."""
    if trace is not None:
        return ["reference"]
    lanes = agents >= LANES_MIN_AGENTS or probes or plastic
    if sample_every is not None and sample_every < LANES_MIN_EVERY and not probes:
        return ["compiled", "lanes", "batched"]
    return (["lanes"] if lanes else []) + ["compiled", "batched"]


class Simulation:
    def __init__(self, net: Network, agents: int | None = None, seed: int | None = None,
                 engine: str = "batched", strict: bool = False, trace=None,
                 probes: list[str] | None = None, skip_idle: bool = True, announce=None):
        """``announce``: a callable(text) told of a slow step before it starts (a C build
        expected to take seconds); by default :func:`ucc.status.say`."""
        self.net = net
        self.agents = agents if agents is not None else net.agents
        if engine != "auto" and engine not in ENGINES:
            raise ValueError(f"unknown engine '{engine}' (auto, reference, batched, compiled "
                             f"or lanes)")
        self.probes: list[Probe] = list(net.probes)
        self.conn_probes: list[ConnProbe] = list(net.connection_probes)
        seen = {p.key for p in self.probes} | {p.key for p in self.conn_probes}
        for key in probes or []:
            # a string: vm.probes.resolve (ProbeError, a KeyError, if it does not resolve)
            p = key if isinstance(key, (Probe, ConnProbe)) else resolve(net, key)
            if p.key not in seen:
                seen.add(p.key)
                (self.conn_probes if isinstance(p, ConnProbe) else self.probes).append(p)
        plastic = any(c.plastic for c in net.connections)
        every = min((p.every for p in self.conn_probes), default=None)
        names = (auto_engines(self.agents, trace, bool(self.probes), plastic, every)
                 if engine == "auto" else [engine])
        self.cost = estimate(net, self.agents)
        self.check_memory(self.cost.total(names[0]), names[0])
        self.seed = seed if seed is not None else net.seed
        self.state = State(net, self.agents, self.seed)
        self.probe_limit = MAX_PROBE_BYTES
        # (engine, why) of every engine engine="auto" could not build before the one it
        # runs on (vm.sim.fallback_note says it to the user)
        self.fallbacks: list[tuple[str, str]] = []
        self.slow_builds: list[str] = []      # of those, the ones skipped as slow to build
        for name in names:
            kw = {"skip_idle": skip_idle} if name != "reference" else {}
            if name in NEEDS_COMPILER:
                kw.update(build_limit=AUTO_BUILD_SECONDS if engine == "auto" else None,
                          announce=announce)
            try:
                self.engine = ENGINES[name](self.state, strict=strict, trace=trace, **kw)
                break
            except CompilerUnavailable as e:
                if engine != "auto":
                    raise
                self.fallbacks.append((name, str(e)))
                if isinstance(e, SlowBuild):
                    self.slow_builds.append(name)
        # neuron probes: per key, the (steps, agents, neurons) int32 chunks recorded so far
        self._records: dict[str, list[np.ndarray]] = {p.key: [] for p in self.probes}
        # connection probes: per key, the (steps, values) chunks of each run() call
        self._samples: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {
            p.key: [] for p in self.conn_probes}

    # ------------------------------------------------------------ running
    @property
    def step_count(self) -> int:
        return self.state.step

    def step(self) -> None:
        if self.conn_probes:                   # sampled by run()
            self.run(1)
        else:
            self._step()

    def _step(self) -> None:
        self.engine.step()
        for p in self.probes:
            self._records[p.key].append(self._read(p).astype(np.int32)[None])

    def run(self, steps: int, progress=None) -> None:
        """Run ``steps`` time steps; ``progress`` is an optional callable(n) per step.
        Connection probes are sampled after every step ``s`` with ``(s + 1) % every ==
        0``; their memory is checked against ``probe_limit`` first (E1133)."""
        self.check_steps(steps)
        need = self.check_probe_memory(steps)
        if not self.conn_probes:
            self._run(steps, progress)
            return
        start = self.state.step
        bufs = []
        try:
            for p in self.conn_probes:
                n = (start + steps) // p.every - start // p.every
                bufs.append((p, np.zeros(n, np.int64),
                             np.zeros((n,) + p.shape(self.net, self.agents),
                                      p.dtype(self.net))))
        except MemoryError:
            raise self._too_big(need, "cannot allocate them") from None
        filled = [0] * len(bufs)
        conns = {p.conn: self._conn(p.conn) for p in self.conn_probes}
        done = 0
        try:
            while done < steps:
                now = self.state.step
                k = min([steps - done] + [p.every - now % p.every for p in self.conn_probes])
                self._run(k, progress)
                done += k
                now = self.state.step
                for i, (p, at, values) in enumerate(bufs):
                    if now % p.every == 0:
                        at[filled[i]] = now - 1
                        values[filled[i]] = VARS[p.var].read(self.state, conns[p.conn])
                        filled[i] += 1
        finally:                                 # a fault keeps the samples taken before it
            for (p, at, values), n in zip(bufs, filled):
                if n:
                    self._samples[p.key].append((at[:n], values[:n]))

    def probe_bytes(self, steps: int) -> int:
        """The memory the probes' records of a run of ``steps`` more steps take
        (vm.cost.probe_bytes)."""
        return probe_bytes(self.net, self.agents, steps, self.probes, self.conn_probes,
                           self.state.step)

    def check_steps(self, steps: int) -> None:
        """E1130 unless ``steps`` more steps keep the step counter within MAX_STEPS."""
        if not 0 <= steps <= MAX_STEPS - self.state.step:
            from ucc.diag import error
            raise error("E1130", f"{self.net.file}: a run of {steps:,} steps: the VM counts "
                                 f"at most {MAX_STEPS:,} steps (2^48)")

    def check_probe_memory(self, steps: int) -> int:
        """probe_bytes(steps), or E1133 when that is over ``probe_limit``, or E1134 when
        the run with them does not fit the machine."""
        need = self.probe_bytes(steps)
        if need > self.probe_limit:
            raise self._too_big(need)
        if need:
            self.check_memory(self.cost.total(self.engine.name) + need, self.engine.name,
                              (need, f"the probes of {steps:,} steps"))
        return need

    def check_memory(self, need: int, engine: str, extra=None) -> None:
        """E1134 when a run that needs ``need`` bytes on ``engine`` does not fit this
        machine (vm.cost.machine_memory, MACHINE_SHARE of it), naming what holds most."""
        have, where = machine_memory()
        if need <= have * MACHINE_SHARE:
            return
        from ucc.diag import error
        parts = sorted(self.cost.parts + ([extra] if extra else []), key=lambda x: -x[0])
        big = "; ".join(f"{what}: {gib(n)}" for n, what in parts[:3] if n)
        raise error("E1134", f"{self.net.file}: this run of {self.agents:,} agent(s) needs "
                             f"about {gib(need)} on the {engine} engine, more than "
                             f"{MACHINE_SHARE:.0%} of the {gib(have)} this machine allows "
                             f"({where})", None,
                    f"the largest parts: {big}" if big else "",
                    "run fewer agents or steps, probe less, or use smaller connections; "
                    "`ucc map NET.yaml --agents N` shows the figures")

    def _too_big(self, need: int, why: str = ""):
        from ucc.diag import error
        gib = 2 ** 30
        return error("E1133", f"{self.net.file}: the probes of this run need "
                              f"{need / gib:.2f} GiB"
                              + (f"; {why}" if why else
                                 f", more than the limit of {self.probe_limit / gib:g} GiB"),
                     None, "sample less often (CONN.VAR@EVERY), probe fewer connections, "
                           "or run fewer steps or agents; `ucc run --probe-memory GIB` "
                           "sets the limit")

    def _run(self, steps: int, progress=None) -> None:
        """``steps`` steps on the engine, recording the neuron probes after each."""
        # in C, without Python between steps: probes are recorded there (lanes), or
        # there are none; otherwise one step at a time, reading the probes after each
        probed = getattr(self.engine, "run_probed", None) if self.probes else None
        fast = None if self.probes else getattr(self.engine, "run", None)
        if probed is not None or fast is not None:
            done = 0
            while done < steps:
                k = steps - done if progress is None else min(steps - done, 1000)
                if probed is None:
                    fast(k)
                else:
                    arrs, fault = probed(k, self.probes)
                    for p, a in zip(self.probes, arrs):
                        self._records[p.key].append(a)      # one (k, agents, n) chunk
                    if fault is not None:
                        raise fault
                done += k
                if progress is not None:
                    progress(k)
            return
        for _ in range(steps):
            self._step()
            if progress is not None:
                progress(1)

    # ------------------------------------------------------------ registers and ports
    def _pop(self, pop: str):
        if pop not in self.state.pops:
            raise KeyError(f"unknown population '{pop}'")
        return self.state.pops[pop]

    def _reg(self, pop: str, name: str) -> int:
        ps = self._pop(pop)
        r = resolve_register(ps.prog, name, self.net.profile)
        if r is None:
            raise KeyError(f"population '{pop}' has no register '{name}'")
        return r

    def get(self, pop: str, name: str) -> np.ndarray:
        """A register, or an output port (this step's payloads, 0 where none was sent),
        or an input port (this step's accumulator): (agents, neurons) int64."""
        return self._read(resolve_probe(self.net, f"{pop}.{name}")).copy()

    def _read(self, p: Probe) -> np.ndarray:
        ps = self.state.pops[p.pop]
        if p.kind == "reg":
            return ps.regs[p.index].copy()
        if p.kind == "out":
            return np.where(ps.sent[p.index], ps.out[p.index], 0)
        return ps.acc[p.index].copy()

    def sent(self, pop: str, port: str) -> np.ndarray:
        """Which neurons sent on ``port`` this step: (agents, neurons) bool."""
        ps = self._pop(pop)
        return ps.sent[ps.prog.outputs[port]].copy()

    def set(self, pop: str, name: str, values) -> None:
        """Set a register for all agents and neurons (values broadcast to (A, N))."""
        ps = self._pop(pop)
        r = self._reg(pop, name)
        lo, hi = self.net.profile.state_range
        v = np.broadcast_to(np.asarray(values, dtype=np.int64), ps.regs[r].shape)
        if (v < lo).any() or (v > hi).any():
            raise ValueError(f"value outside the register range [{lo}, {hi}]")
        ps.regs[r] = v
        ps.idle = False

    def traces(self, pop: str) -> np.ndarray:
        """Post-synaptic traces y1..yT: (T, agents, neurons)."""
        return self._pop(pop).traces.copy()

    def inject(self, pop: str, port: str, values, neurons=None) -> None:
        """Add ``values`` to input port ``port`` of the next step's accumulators."""
        ps = self._pop(pop)
        if port not in ps.prog.inputs:
            raise KeyError(f"population '{pop}' has no input port '{port}'")
        k = ps.prog.inputs[port]
        v = np.asarray(values, dtype=np.int64)
        if neurons is None:
            ps.pending[k] += v
        else:
            ps.pending[k][:, neurons] += v
        ps.has_pending = True

    # ------------------------------------------------------------ synapses
    def connection_var(self, conn: str, var: str) -> np.ndarray:
        """A variable of a connection as a connection probe records it (vm.probes.VARS):
        ``w``, ``t``: (agents, post, pre); a post trace ``yK``: (agents, post).  KeyError
        (vm.probes.ProbeError) for an unknown connection or variable."""
        connection_probe(self.net, conn, var)
        return np.array(VARS[var].read(self.state, self._conn(conn)), dtype=np.int64)

    def weights(self, conn: str, agents: int | None = None) -> np.ndarray:
        """(agents, post, pre) weights of a connection (static ones broadcast); only the
        first ``agents`` agents when given."""
        cs = self._conn(conn)
        n = self.agents if agents is None else min(agents, self.agents)
        if cs.conn.plastic:
            return cs.W[:n].copy()
        return np.broadcast_to(cs.W, (n,) + cs.W.shape).copy()

    def tags(self, conn: str) -> np.ndarray:
        cs = self._conn(conn)
        if cs.T is None:
            raise KeyError(f"connection '{conn}' is not plastic")
        return cs.T.copy()

    def set_weights(self, conn: str, values) -> None:
        cs = self._conn(conn)
        cs.__dict__.pop("memo", None)
        lo, hi = self.net.profile.weight_range
        v = np.asarray(values, dtype=np.int64)
        if (v < lo).any() or (v > hi).any():
            raise ValueError(f"weight outside [{lo}, {hi}]")
        if cs.conn.plastic:
            cs.W[...] = np.where(cs.mask, np.broadcast_to(v, cs.W.shape), 0)
        else:
            cs.W[...] = np.where(cs.mask, v, 0)
            cs.refresh(self.net)

    def _conn(self, name: str):
        for cs in self.state.conns:
            if cs.conn.name == name:
                return cs
        raise KeyError(f"unknown connection '{name}'")

    # ------------------------------------------------------------ results
    def probe_arrays(self) -> dict[str, np.ndarray]:
        """Probe records: key -> (steps, agents, neurons) int32 (values fit 32 bits)."""
        out = {}
        for p in self.probes:
            rec = self._records[p.key]
            size = self.net.populations[p.pop].size
            out[p.key] = (rec[0] if len(rec) == 1 else np.concatenate(rec) if rec else
                          np.zeros((0, self.agents, size), np.int32))
        return out

    def connection_probe_arrays(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Connection probe records: key -> (steps, values): the sampled step numbers
        (samples,) int64 (counting from 0) and the values (samples, agents, ...) in the
        narrowest integer type of the variable (vm.probes.ConnProbe.dtype)."""
        out = {}
        for p in self.conn_probes:
            chunks = self._samples[p.key]
            if len(chunks) == 1:
                out[p.key] = chunks[0]
            elif chunks:
                out[p.key] = (np.concatenate([c[0] for c in chunks]),
                              np.concatenate([c[1] for c in chunks]))
            else:
                out[p.key] = (np.zeros(0, np.int64),
                              np.zeros((0,) + p.shape(self.net, self.agents),
                                       p.dtype(self.net)))
        return out

    def overflows(self) -> dict[str, np.ndarray]:
        """Overflow events per register (and accumulator / trace clips), per agent:
        'POP.REG' -> (agents,) counts; only entries that ever counted."""
        out = {}
        for name, ps in self.state.pops.items():
            names = ps.prog.reg_names()
            for r in range(ps.ovf.shape[0]):
                if ps.ovf[r].any():
                    out[f"{name}.{names.get(r, f'r{r}')}"] = ps.ovf[r].copy()
            inv = {v: k for k, v in ps.prog.inputs.items()}
            for k in range(ps.acc_clips.shape[0]):
                if ps.acc_clips[k].any():
                    out[f"{name}.{inv.get(k, k)}(accumulator)"] = ps.acc_clips[k].copy()
            for k in range(ps.trace_clips.shape[0]):
                if ps.trace_clips[k].any():
                    out[f"{name}.y{k + 1}(trace)"] = ps.trace_clips[k].copy()
        for cs in self.state.conns:
            if cs.clips.any():
                out[f"{cs.conn.name}(learning)"] = cs.clips.copy()
        return out

    def snapshot(self) -> dict[str, np.ndarray]:
        """Every piece of state, for differential tests."""
        snap = {}
        for name, ps in self.state.pops.items():
            for f in ("regs", "acc", "out", "sent", "traces", "ovf", "acc_clips", "trace_clips"):
                snap[f"{name}.{f}"] = getattr(ps, f).copy()
        for cs in self.state.conns:
            snap[f"{cs.conn.name}.W"] = np.asarray(cs.W).copy()
            if cs.T is not None:
                snap[f"{cs.conn.name}.T"] = cs.T.copy()
                snap[f"{cs.conn.name}.TX"] = cs.TX.copy()
                snap[f"{cs.conn.name}.TY"] = cs.TY.copy()
            if cs.D is not None:
                snap[f"{cs.conn.name}.D"] = cs.D.copy()
            for name, H in cs.H.items():
                snap[f"{cs.conn.name}.{name}"] = H.copy()
            snap[f"{cs.conn.name}.clips"] = cs.clips.copy()
        return snap

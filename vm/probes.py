"""Probes: what a run records, and the one table of what a connection probe can read.

A *neuron probe* (``POP.NAME``, :class:`vm.spec.Probe`) records a register or port of a
population after every step.  A *connection probe* (``CONN.VAR`` or ``CONN.VAR@EVERY``,
:class:`ConnProbe`) records one variable of one connection after every ``every``-th
step: after step ``s`` (counting from 0) when ``(s + 1) % every == 0``.

:data:`VARS` lists the variables a connection probe can read: each one names its axes,
its width in the chip profile, whether it needs a plastic connection, and a function
reading it from the run's :class:`vm.state.State` as an (agents, ...) array.  A new
piece of learning state is one entry there; :meth:`vm.sim.Simulation.connection_var`,
the probes, ``--out`` and the memory estimate take it from the table.

Names: populations and connections share the namespace of the string form
(``ucc run --probe``, ``probes:`` strings), so a name that is both is refused (E1132);
a file's ``probes:`` may name a connection explicitly with a mapping
``{connection: NAME, var: VAR, every: N}``.
"""
from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ucc.diag import did_you_mean

from .semantics import epoch_time
from .spec import Connection, Network, Probe, resolve_probe

MAX_EVERY = 1 << 40


@dataclass(frozen=True)
class ConnVar:
    """A variable of a connection that a probe can record."""
    axes: str                      # "synapse": (post, pre); "post": (post,); "pre": (pre,)
    bits: Callable                 # profile -> a signed width holding every value (a
                                   # trace in [0, 2^trace_bits - 1]: trace_bits + 1)
    plastic: bool                  # only plastic connections have it
    read: Callable                 # (state, conn_state) -> (agents, ...) array or view
    what: str                      # for messages and docs
    has: Callable | None = None    # (net, connection) -> whether it has it (else: all,
                                   # or all plastic ones)


def _weights(st, cs):
    if cs.conn.plastic:
        return cs.W
    return np.broadcast_to(cs.W, (st.agents,) + cs.W.shape)


def _kept_trace(st, cs, name: str):
    """A trace the connection's learning keeps, as it is after the last step run: the
    row of the epoch's history for that step (vm.state.ConnState.H)."""
    return cs.H[name][epoch_time(st.step - 1, cs.conn.learning.t_epoch) if st.step else 0]


def _post_trace(k: int):
    """yK: the connection's own spike-driven trace when it keeps one, else the post
    population's (set by its program's ``trace``)."""
    name = f"y{k + 1}"

    def read(st, cs):
        if name in cs.H:
            return _kept_trace(st, cs, name)
        return st.pops[cs.conn.post].traces[k]
    return read


def _pre_trace(name: str):
    return lambda st, cs: _kept_trace(st, cs, name)


def _vars() -> dict[str, ConnVar]:
    table = {
        "w": ConnVar("synapse", lambda p: p.weight_bits, False, _weights, "weights"),
        "t": ConnVar("synapse", lambda p: p.tag_bits, True, lambda st, cs: cs.T, "tags"),
    }
    # y1..y3: the connection's spike-driven traces, or the post population's (set by its
    # program's `trace`), as many as the profile has; x1, x2: the pre-synaptic traces of
    # a connection that keeps them; d: the delays of rules that use them
    for k in range(3):
        table[f"y{k + 1}"] = ConnVar("post", lambda p: p.trace_bits + 1, False, _post_trace(k),
                                     f"post trace y{k + 1}",
                                     lambda net, c, k=k: k < net.profile.traces)
    for name in ("x1", "x2"):
        table[name] = ConnVar("pre", lambda p: p.trace_bits + 1, True, _pre_trace(name),
                              f"pre trace {name}",
                              lambda net, c, name=name: name in c.learning.spike_traces)
    table["d"] = ConnVar("synapse", lambda p: p.delay_bits + 1, True, lambda st, cs: cs.D,
                         "delays", lambda net, c: c.learning.uses_delay)
    return table


VARS: dict[str, ConnVar] = _vars()


def connection_vars(net: Network, conn: Connection) -> dict[str, ConnVar]:
    """The variables of ``conn`` a probe can record under the network's profile."""
    return {name: v for name, v in VARS.items()
            if (conn.plastic or not v.plastic) and (v.has is None or v.has(net, conn))}


@dataclass
class ConnProbe:
    key: str                       # "CONN.VAR" (every 1) or "CONN.VAR@EVERY"
    conn: str
    var: str
    every: int

    def shape(self, net: Network, agents: int) -> tuple[int, ...]:
        """The shape of one sample: (agents, post, pre), (agents, post) or (agents, pre)."""
        post, pre = net.connection(self.conn).weights.shape
        return (agents,) + {"synapse": (post, pre), "post": (post,), "pre": (pre,)}[
            VARS[self.var].axes]

    def dtype(self, net: Network) -> np.dtype:
        """The narrowest signed integer type holding the variable's values."""
        bits = VARS[self.var].bits(net.profile)
        return np.dtype(next(t for t in (np.int8, np.int16, np.int32, np.int64)
                             if np.iinfo(t).bits >= bits))

    def sample_bytes(self, net: Network, agents: int) -> int:
        return int(np.prod(self.shape(net, agents))) * self.dtype(net).itemsize


class ProbeError(KeyError):
    """A probe that does not resolve.  ``code`` is E1131/E1132 for connection probes and
    ambiguous names, None for a neuron probe (the caller's code: E1120 in a file, E1130
    on the command line)."""

    def __init__(self, message: str, code: str | None = None, *notes: str):
        super().__init__(message)
        self.message = message
        self.code = code
        self.notes = [n for n in notes if n]


def probe_key(conn: str, var: str, every: int) -> str:
    return f"{conn}.{var}" if every == 1 else f"{conn}.{var}@{every}"


def connection_probe(net: Network, conn: str, var: str, every: int = 1) -> ConnProbe:
    """A probe of ``var`` of the connection named ``conn``; ProbeError (E1131) if there
    is no such connection or variable."""
    names = [c.name for c in net.connections]
    if conn not in names:
        raise ProbeError(f"no connection named '{conn}'", "E1131",
                         did_you_mean(conn, names) or
                         (f"connections: {', '.join(names)}" if names else
                          "the network has no connections"))
    c = net.connection(conn)
    have = connection_vars(net, c)
    if var not in have:
        if var in VARS and VARS[var].plastic:
            raise ProbeError(f"connection '{conn}' is not plastic: it has no "
                             f"{VARS[var].what}", "E1131",
                             f"it has: {', '.join(have)}")
        raise ProbeError(f"connection '{conn}' has no variable '{var}'", "E1131",
                         did_you_mean(var, have) or f"it has: {', '.join(have)}")
    if not 1 <= every <= MAX_EVERY:
        raise ProbeError(f"sampling interval {every} is outside [1, {MAX_EVERY}]", "E1131")
    return ConnProbe(probe_key(conn, var, every), conn, var, every)


_EVERY = re.compile(r"[0-9]+")


def resolve(net: Network, text: str) -> Probe | ConnProbe:
    """A probe from its string form: ``POP.NAME`` (a neuron probe, every step) or
    ``CONN.VAR`` / ``CONN.VAR@EVERY`` (a connection probe).  ProbeError if it does not
    resolve, with a did-you-mean where one helps."""
    body, at, every_text = text.rpartition("@") if "@" in text else (text, "", "")
    every = 1
    if at:
        if not _EVERY.fullmatch(every_text) or int(every_text) < 1:
            raise ProbeError(f"probe '{text}': the sampling interval after '@' must be a "
                             f"whole number of steps >= 1, got '{every_text}'", "E1131",
                             "write CONN.VAR@EVERY, e.g. qtable.w@10")
        every = int(every_text)
    pop = body.partition(".")[0]
    conn, dot, var = body.rpartition(".")
    conns = [c.name for c in net.connections]
    if not dot:
        if body in net.populations:
            prog = net.populations[body].program
            names = list(prog.reg_index) + list(prog.outputs) + list(prog.inputs)
            note = "name a register or port of it: " + ", ".join(f"{body}.{n}"
                                                                  for n in names[:6])
        elif body in conns:
            have = connection_vars(net, net.connection(body))
            note = f"name a variable of it: {', '.join(f'{body}.{v}' for v in have)}"
        else:
            note = did_you_mean(body, list(net.populations) + conns)
        raise ProbeError(f"probe '{text}': expected POP.NAME or CONN.VAR",
                         "E1131" if body in conns else None, note)
    is_pop, is_conn = pop in net.populations, conn in conns
    if is_pop and is_conn:
        both = (f"'{conn}' names both a population and a connection" if pop == conn else
                f"it reads as population '{pop}' and as connection '{conn}'")
        raise ProbeError(f"probe '{text}': {both}", "E1132",
                         "rename the connection, or name it explicitly in the file's "
                         f"probes: {{connection: {conn}, var: {var}"
                         + (f", every: {every}" if every != 1 else "") + "}")
    if is_conn:
        try:
            return connection_probe(net, conn, var, every)
        except ProbeError as e:
            raise ProbeError(f"probe '{text}': {e.message}", e.code, *e.notes) from None
    if is_pop:
        if at:
            raise ProbeError(f"probe '{text}': a sampling interval is for connection "
                             f"probes ('{pop}' is a population; neuron probes record "
                             f"every step)", "E1131")
        try:
            return resolve_probe(net, body)
        except KeyError as e:
            raise ProbeError(e.args[0]) from None
    note = did_you_mean(conn, list(net.populations) + conns)
    raise ProbeError(f"no population or connection named '{conn}' in probe '{text}'",
                     None, note)


def load_probe(y, net: Network) -> None:
    """One item of a network file's ``probes:`` (a :class:`vm.yamlnode.Y`): a string
    (:func:`resolve`) or a mapping ``{connection: NAME, var: VAR, every: N}``; appended to
    ``net.probes`` or ``net.connection_probes`` (once per key)."""
    if y.is_map:
        f = y.fields(("connection", "var"), ("every",),
                     "a probe: 'POP.NAME', 'CONN.VAR@EVERY' or {connection, var, every}")
        conn, var = f["connection"].string(), f["var"].string()
        every = f["every"].integer(1, MAX_EVERY) if "every" in f else 1
        try:
            probe = connection_probe(net, conn, var, every)
        except ProbeError as e:
            known = any(c.name == conn for c in net.connections)
            at = f["var"] if known else f["connection"]
            raise at.err(e.code, e.message, *e.notes) from None
    else:
        text = y.string("a probe: 'POP.NAME', 'CONN.VAR@EVERY' or {connection, var, every}")
        try:
            probe = resolve(net, text)
        except ProbeError as e:
            raise y.err(e.code or "E1120", e.message, *e.notes) from None
    add_probe(net, probe)


def add_probe(net: Network, probe: Probe | ConnProbe) -> None:
    """Append a probe to the network's neuron or connection probes, once per key."""
    into = net.connection_probes if isinstance(probe, ConnProbe) else net.probes
    if all(p.key != probe.key for p in into):
        into.append(probe)

"""What the network checks share: the loaded network, the YAML positions of its parts,
and per population the facts the compiler's interval analysis gives about its
program's words (with the ranges the network gives its registers and ports: flow.py).

The loader keeps no YAML positions on most of what it builds, so :class:`Where` reads
the network file again (``vm.yamlnode.compose``, cached) and finds each part by the
order the loader builds it in: populations by name, connections by index, probes by
their ``POP.NAME`` string, injections by index.  A network built in Python (no file)
has no positions: its warnings carry none.
"""
from __future__ import annotations

from pathlib import Path

from ucc.diag import Diagnostic, DiagnosticError, Span

from ..spec import Network
from ..yamlnode import Y, compose
from .flow import Facts, Flow

Interval = tuple[int, int]


class Where:
    """YAML positions of a network file's parts (all None when there is no file).
    ``text``: the network's text when it was not read from ``net.file`` (stdin)."""

    def __init__(self, net: Network, text: str | None = None):
        self.file = net.file
        self.top: dict[str, Y] = {}
        self._seqs: dict[str, list[Y]] = {}
        self._maps: dict[int, tuple] = {}
        self._probes: dict | None = None
        try:
            if text is None:
                text = Path(net.file).read_text(encoding="utf-8")
            root = compose(text, net.file)
            self.top = root.mapping() if root.is_map else {}
        except (OSError, UnicodeDecodeError, DiagnosticError):
            pass

    def _seq(self, key: str) -> list[Y]:
        # each list is made once: a check asks for one entry per connection, and a
        # network of 10,000 connections made the lint quadratic (minutes)
        if key not in self._seqs:
            y = self.top.get(key)
            self._seqs[key] = y.items() if y is not None and y.is_seq else []
        return self._seqs[key]

    def _map(self, y: Y | None) -> dict[str, Y]:
        if y is None or not y.is_map:
            return {}
        if id(y.node) not in self._maps:
            self._maps[id(y.node)] = (y.node, y.mapping())    # the node, kept alive
        return self._maps[id(y.node)][1]

    @staticmethod
    def key_span(y: Y) -> Span:
        """The span of a mapping entry's key (``y`` is its value)."""
        return Y(y.key_node, y.file, y.path).span

    def population(self, name: str, key: str | None = None) -> Span | None:
        """The population's name (or the value of its ``key``, e.g. ``program``)."""
        y = self._map(self.top.get("populations")).get(name)
        if y is None:
            return None
        if key is not None:
            sub = self._map(y).get(key)
            return sub.span if sub is not None else None
        return self.key_span(y)

    def connection(self, index: int, key: str | None = None) -> Span | None:
        """Connection ``index`` (its ``from``, ``to``, ``learning`` ... value with ``key``)."""
        items = self._seq("connections")
        if not 0 <= index < len(items):
            return None
        y = items[index]
        if key is None:
            return y.span
        sub = self._map(y).get(key)
        return sub.span if sub is not None else y.span

    def rule(self, index: int) -> Span | None:
        """The ``rule`` value of connection ``index``'s ``learning`` mapping."""
        items = self._seq("connections")
        if not 0 <= index < len(items):
            return None
        lr = self._map(self._map(items[index]).get("learning"))
        y = lr.get("rule")
        return y.span if y is not None else self.connection(index, "learning")

    def inject(self, index: int, key: str = "to") -> Span | None:
        items = self._seq("inject")
        if not 0 <= index < len(items):
            return None
        sub = self._map(items[index]).get(key)
        return sub.span if sub is not None else items[index].span

    def probe(self, key: str) -> Span | None:
        if self._probes is None:
            self._probes = {}
            for y in reversed(self._seq("probes")):          # the first of a repeat wins
                if y.is_scalar:
                    self._probes[y.value()] = y.span
        return self._probes.get(key)


class Context:
    """A network being linted: its parts' positions and, per population, the facts of
    its program under the ranges the network gives it (:class:`~vm.netlint.flow.Flow`,
    computed at the first question)."""

    def __init__(self, net: Network, where: Where | None = None):
        self.net = net
        self.profile = net.profile
        self.where = where if where is not None else Where(net)
        self._flow: Flow | None = None

    @property
    def flow(self) -> Flow:
        if self._flow is None:
            self._flow = Flow(self.net)
        return self._flow

    def facts(self, pop_name: str) -> Facts:
        return self.flow.facts[pop_name]

    def incoming(self, pop: str, port: int) -> list:
        return [c for c in self.net.connections if c.post == pop and c.post_port == port]

    def injected(self, pop: str, port: int) -> list:
        return [i for i in self.net.injects if i.pop == pop and i.port == port]

    @staticmethod
    def warning(code: str, message: str, span: Span | None, *notes: str) -> Diagnostic:
        return Diagnostic("warning", code, message, span, [n for n in notes if n])


def in_name(prog, index: int) -> str:
    return next((n for n, i in prog.inputs.items() if i == index), f"in{index}")


def out_name(prog, index: int) -> str:
    return next((n for n, i in prog.outputs.items() if i == index), f"out{index}")


def trace_kind(learning, name: str) -> str:
    """How a rule variable ``name`` (yK) gets its value: the connection's Learning says
    (``Learning.trace_kind``: "spike" for a spike-driven trace, "program" for one the
    post program sets with ``trace``); "program" when it cannot say."""
    ask = getattr(learning, "trace_kind", None)
    return ask(name) if callable(ask) else "program"


def interval_text(iv: Interval) -> str:
    return f"{iv[0]}..{iv[1]}"

"""YAML with positions: every value knows its file, key path and line.

The network loader walks ``yaml.compose`` nodes through :class:`Y`, so that every error
can name the file, the key path (``connections[2].weight``) and the line and column of
the offending value, and unknown keys get a "did you mean" note.
"""
from __future__ import annotations

import yaml

from ucc import cache, status
from ucc.diag import DiagnosticError, Span, did_you_mean, error, python_error_text

_MAP, _SEQ = yaml.MappingNode, yaml.SequenceNode

# A text above BIG_YAML_CHARS is parsed by libyaml where PyYAML has it (about three times
# faster than the Python parser; the same nodes and marks, its own wording of a syntax
# error) and not kept in the start-up cache (unpickling a tree that large takes longer
# than parsing it); above SAY_YAML_CHARS the command line says that it is reading.
BIG_YAML_CHARS = 256 << 10
SAY_YAML_CHARS = 1 << 20
YAML_SECONDS_PER_CHAR = 1.5e-6          # libyaml's compose on this kind of machine
C_LOADER = getattr(yaml, "__with_libyaml__", False)


_CONSTRUCTOR = yaml.constructor.SafeConstructor()


def _construct(node):
    # SafeLoader's constructor alone (a whole SafeLoader("") would also set up a reader,
    # scanner and parser that constructing a composed node never uses), one for the
    # process: its memo of constructed nodes is emptied after each value
    try:
        return _CONSTRUCTOR.construct_object(node, deep=True)
    finally:                       # also after an error part-way through a value
        _CONSTRUCTOR.constructed_objects.clear()
        _CONSTRUCTOR.recursive_objects.clear()
        _CONSTRUCTOR.state_generators.clear()
        _CONSTRUCTOR.deep_construct = False


class Y:
    """A YAML node plus its file and key path."""

    def __init__(self, node, file: str, path: str = ""):
        self.node = node
        self.file = file
        self.path = path

    # ------------------------------------------------------------ position / errors
    @property
    def span(self) -> Span:
        m = self.node.start_mark
        e = self.node.end_mark
        end_col = e.column + 1 if e.line == m.line else None
        return Span(self.file, m.line + 1, m.column + 1, e.line + 1, end_col)

    def err(self, code: str, message: str, *notes: str, span: Span | None = None
            ) -> DiagnosticError:
        where = f"{self.path}: " if self.path else ""
        return error(code, where + message, span or self.span, *notes)

    # ------------------------------------------------------------ kinds
    @property
    def is_map(self) -> bool:
        return isinstance(self.node, _MAP)

    @property
    def is_seq(self) -> bool:
        return isinstance(self.node, _SEQ)

    @property
    def is_scalar(self) -> bool:
        return isinstance(self.node, yaml.ScalarNode)

    def value(self):
        try:
            return _construct(self.node)
        except yaml.YAMLError as e:
            raise self.err("E1102", f"bad value ({e})") from None
        except ValueError as e:     # an integer of over 4,300 digits, a date like 2024-13-01
            raise self.err("E1102", f"bad value ({python_error_text(e)})") from None

    # ------------------------------------------------------------ mappings
    def mapping(self, what: str = "a mapping") -> dict[str, "Y"]:
        if not self.is_map:
            raise self.err("E1103", f"expected {what}, got {self.describe()}")
        out: dict[str, Y] = {}
        for k, v in self.node.value:
            if not isinstance(k, yaml.ScalarNode):
                raise Y(k, self.file, self.path).err("E1103", "keys must be plain names")
            name = str(k.value)
            sub = f"{self.path}.{name}" if self.path else name
            if name in out:
                raise Y(k, self.file, sub).err("E1104", f"key '{name}' appears twice")
            out[name] = Y(v, self.file, sub)
            out[name].key_node = k
        return out

    def fields(self, required: tuple[str, ...], optional: tuple[str, ...],
               what: str = "a mapping") -> dict[str, "Y"]:
        """The mapping, checked: unknown keys get 'did you mean', missing ones an error."""
        m = self.mapping(what)
        allowed = tuple(dict.fromkeys(required + optional))
        for name, y in m.items():
            if name not in allowed:
                kspan = Y(y.key_node, self.file, y.path).span
                raise y.err("E1105", f"unknown key '{name}'",
                            did_you_mean(name, allowed) or
                            f"allowed keys: {', '.join(allowed)}", span=kspan)
        for name in required:
            if name not in m:
                raise self.err("E1106", f"missing key '{name}'")
        return m

    def items(self) -> list["Y"]:
        if not self.is_seq:
            raise self.err("E1103", f"expected a list, got {self.describe()}")
        return [Y(n, self.file, f"{self.path}[{i}]") for i, n in enumerate(self.node.value)]

    # ------------------------------------------------------------ scalars
    def describe(self) -> str:
        if self.is_map:
            return "a mapping"
        if self.is_seq:
            return "a list"
        v = self.value()
        return "nothing" if v is None else f"{type(v).__name__} {v!r}"

    def integer(self, lo: int | None = None, hi: int | None = None, what: str = "an integer"
                ) -> int:
        v = self.value() if self.is_scalar else None
        if not isinstance(v, int) or isinstance(v, bool):
            raise self.err("E1103", f"expected {what}, got {self.describe()}")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            rng = f"[{lo}, {hi}]" if hi is not None else f">= {lo}"
            raise self.err("E1107", f"{v} is outside {rng}")
        return v

    def string(self, what: str = "a string") -> str:
        v = self.value() if self.is_scalar else None
        if not isinstance(v, str):
            raise self.err("E1103", f"expected {what}, got {self.describe()}")
        return v

    def boolean(self) -> bool:
        v = self.value() if self.is_scalar else None
        if not isinstance(v, bool):
            raise self.err("E1103", f"expected true or false, got {self.describe()}")
        return v

    def string_col(self, index: int) -> Span:
        """The position of character ``index`` of a single-line scalar string."""
        m = self.node.start_mark
        style = getattr(self.node, "style", None)
        if style in ("|", ">"):
            # block scalar: text starts on the next line, indented
            raw = self.node.value
            line_no = raw.count("\n", 0, index)
            start = raw.rfind("\n", 0, index) + 1
            indent = m.column + 2
            try:
                src = m.buffer.splitlines()[m.line + 1 + line_no] if m.buffer else ""
                indent = len(src) - len(src.lstrip(" "))
            except IndexError:
                pass
            return Span(self.file, m.line + 2 + line_no, indent + 1 + index - start)
        off = 1 if style in ("'", '"') else 0
        return Span(self.file, m.line + 1, m.column + 1 + off + index)


MAX_DEPTH = 100          # nested lists and mappings; a network needs five


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing collections nested deeper than MAX_DEPTH where
    they start (its composer recurses: a few hundred levels reach Python's limit)."""

    def __init__(self, stream):
        super().__init__(stream)
        self.depth = 0

    def compose_node(self, parent, index):
        if self.depth >= MAX_DEPTH:
            raise yaml.composer.ComposerError(
                None, None, f"lists and mappings nested more than {MAX_DEPTH} deep",
                self.peek_event().start_mark)
        self.depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


def _check_depth(text: str) -> None:
    """MAX_DEPTH for libyaml's composer, which the Python hook of _Loader does not reach:
    one pass over its event stream (about a tenth of composing)."""
    depth = 0                      # a node at depth d has d collections around it
    for ev in yaml.parse(text, Loader=yaml.CSafeLoader):
        if isinstance(ev, _NODE) and depth >= MAX_DEPTH:       # as _Loader counts nodes
            raise yaml.composer.ComposerError(
                None, None, f"lists and mappings nested more than {MAX_DEPTH} deep",
                ev.start_mark)
        if isinstance(ev, _OPEN):
            depth += 1
        elif isinstance(ev, _CLOSE):
            depth -= 1


_OPEN = (yaml.SequenceStartEvent, yaml.MappingStartEvent)
_NODE = _OPEN + (yaml.ScalarEvent, yaml.AliasEvent)
_CLOSE = (yaml.SequenceEndEvent, yaml.MappingEndEvent)


def compose(text: str, file: str) -> Y:
    """Parse YAML text into a :class:`Y`; malformed YAML becomes a positioned diagnostic.

    The node tree of a text composed before comes from the start-up cache (ucc/cache.py):
    the same nodes, marks and buffer as composing again; malformed YAML is never stored."""
    big = len(text) > BIG_YAML_CHARS
    k = None if big else cache.key("yaml", yaml.__version__, text)
    node = None if big else cache.load("yaml", k)
    if isinstance(node, yaml.Node):
        return Y(node, file)
    if len(text) > SAY_YAML_CHARS:
        status.say(f"reading {file}: {len(text) / 1e6:.1f} MB of YAML, about "
                   f"{len(text) * YAML_SECONDS_PER_CHAR:.0f} s")
    try:
        if big and C_LOADER:
            _check_depth(text)
            node = yaml.compose(text, Loader=yaml.CSafeLoader)
        else:
            node = yaml.compose(text, Loader=_Loader)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        span = Span(file, mark.line + 1, mark.column + 1) if mark else None
        msg = e.problem or str(e)
        note = ""
        if e.context and e.context_mark is not None:
            note = f"{e.context} at line {e.context_mark.line + 1}"
        raise error("E1101", f"malformed YAML: {msg}", span, note) from None
    except yaml.YAMLError as e:
        raise error("E1101", f"{file}: malformed YAML: {e}") from None
    if node is None:
        raise error("E1101", f"{file}: empty network file", Span(file, 1, 1))
    if not big:
        cache.store("yaml", k, node)
    return Y(node, file)


__all__ = ["Y", "compose", "DiagnosticError"]

"""Seeded random mutants of the files ucc reads, for the adversarial tests
(tests/adversarial/test_mutations.py).

``mutant(text, fmt, rng)`` returns ``(what, data)``: the mutations applied, in words,
and the mutated bytes.  The same ``random.Random`` seed gives the same mutant.  A
mutant applies one to three mutations, each at one of three levels:

* structure (``fmt`` json, yaml, toml, csv): the text is parsed and its tree changed: a
  value's type, a key dropped, repeated or misspelt, a huge size, many entries, deep
  nesting, and in YAML values shared through anchors and aliases up to an alias bomb
  ("billion laughs"); then written back (JSON and TOML by the writers below, which can
  repeat a key);
* tokens and lines: lines swapped, deleted or repeated; a number replaced by a huge,
  negative, float, boolean, ``nan``, ``1e309`` or 5,000-digit value; a name replaced by a
  near miss; a string by a special path; deep brackets inserted;
* bytes: bits flipped, runs inserted, deleted or repeated, the file cut short, bytes
  that are not UTF-8, NULs.

``fmt`` is one of :data:`FORMATS`: ``uc`` (source), ``json`` (a .ucx object, a policy,
an experiment record), ``yaml`` (a network), ``toml`` (a chip profile), ``csv``
(agents.csv).
"""
from __future__ import annotations

import copy
import csv
import io
import json
import math
import random
import re
import sys

import yaml

if sys.version_info >= (3, 11):
    import tomllib
else:                                   # Python 3.10: tomllib's own source, as tomli
    import tomli as tomllib

FORMATS = ("uc", "json", "yaml", "toml", "csv")

HUGE_DIGITS = "9" * 5000
NUMBERS = ["99999999999999999999", "-1", "-2147483649", "2147483648", "1.5", "-0.25", "0",
           "-0", "true", "false", "nan", "NaN", "inf", "-inf", "1e309", "-1e309", "1e-400",
           HUGE_DIGITS, "-" + HUGE_DIGITS, "0x7fffffff", "0b101", "1_000", "null", "",
           "1000000000", "18446744073709551616", "4294967296", "65536", "1e9"]
STRINGS = ["", "/dev/zero", "/dev/stdin", "/proc/self/status", ".", "..", "/", "nope.uc",
           "x" * 100_000, "a\x00b", "\u00e9\u2603", "../" * 50 + "etc/passwd",
           "programs/gate.uc", "gate.ucx", "CartPole-v9", "ucc-policy/2", "vm,cpu"]
ODD_BYTES = [b"\x00", b"\xff", b"\xfe\xff", b"\xc3\x28", b"\xed\xa0\x80", b"\xef\xbb\xbf",
             b"\xe9", b"\r", b"\r\n", b"\t", b"\x1b[2J", b"\xf4\x90\x80\x80", b"\x80"]
DEPTHS = (60, 1000, 100_000)
# a mutant stays below MAX_NODES values once its aliases are expanded (and so below a
# few MiB of text): a 200,000-entry list of 72-entry lists, or a line of a long JSON
# repeated 5,000 times, would cost the generator gigabytes
MAX_NODES = 1_000_000
MAX_TEXT = 8 << 20
# entries of a list made long, per format (pure-Python YAML parsing is the slowest)
MANY = {"yaml": (100, 1000, 10_000), None: (100, 1000, 10_000, 200_000)}

# libyaml's loader and dumper where PyYAML has them (the same documents, faster)
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_YAML_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w.])")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"')


# ------------------------------------------------------------------ trees
class Pairs(list):
    """A mapping written as its (key, value) pairs, so that a key may repeat."""


def near_miss(name: str, rng: random.Random) -> str:
    """``name`` one edit away: a letter dropped, doubled, swapped or changed, the case
    flipped, or a suffix."""
    if not name:
        return "x"
    i = rng.randrange(len(name))
    how = rng.randrange(6)
    if how == 0 and len(name) > 1:
        return name[:i] + name[i + 1:]
    if how == 1:
        return name[:i] + name[i] + name[i:]
    if how == 2 and len(name) > 1:
        j = min(i + 1, len(name) - 1)
        chars = list(name)
        chars[i], chars[j] = chars[j], chars[i]
        return "".join(chars)
    if how == 3:
        return name[:i] + rng.choice("aeioux_1") + name[i + 1:]
    if how == 4:
        return name.swapcase()
    return name + rng.choice(["s", "_", "2", "x"])


def _zoo(rng: random.Random, old):
    """A replacement value of another type or an extreme size."""
    choices = [None, True, False, 0, -1, 1, 10 ** 9, 2 ** 31, 2 ** 63, -2 ** 63 - 1,
               10 ** 30, int(HUGE_DIGITS[:400]), 1.5, -0.5, math.nan, math.inf, -math.inf,
               1e300, [], {}, [1, 2], {"a": 1}, [[1, 2], [3]], rng.choice(STRINGS)]
    if isinstance(old, str):
        choices += [near_miss(old, rng), old * 3, old.upper()]
    if isinstance(old, (int, float)) and not isinstance(old, bool):
        choices += [-old, old * 1000, old + 1, old - 1, str(old)]
        if abs(old) < 1e300:
            choices.append(float(old))
    return rng.choice(choices)


def _slots(tree) -> list[tuple]:
    """Every (container, key, path) of the tree, containers included; a shared or
    recursive container (a YAML alias) is walked once."""
    out, seen, stack = [], set(), [(tree, ())]
    while stack:
        node, path = stack.pop()
        if not isinstance(node, (dict, list)) or id(node) in seen:
            continue
        seen.add(id(node))
        for k, v in (node.items() if isinstance(node, dict) else enumerate(node)):
            out.append((node, k, path + (k,)))
            stack.append((v, path + (k,)))
    return out


class TooLarge(Exception):
    """A tree that would be written with more than MAX_NODES values."""


def nodes(tree, limit: int = MAX_NODES) -> int:
    """The values in ``tree`` with shared containers counted each time they appear (as
    a reader expanding YAML aliases sees them), counting stops past ``limit``; a
    recursive tree counts as ``limit + 1``."""
    count, stack = 0, [(tree, frozenset())]
    while stack and count <= limit:
        x, above = stack.pop()
        count += 1
        if isinstance(x, (dict, list)):
            if id(x) in above:
                return limit + 1
            inner = above | {id(x)}
            stack.extend((v, inner) for v in (x.values() if isinstance(x, dict) else x))
    return count


def _alias_bomb(width: int, depth: int):
    """A list holding ``width`` references to a list holding ``width`` references ... :
    written as YAML, every level is an anchor and its aliases (width ** depth leaves
    once expanded)."""
    level = ["lol"] * width
    for _ in range(depth):
        level = [level] * width
    return level


def _nest(value, depth: int, as_map: bool):
    for _ in range(depth):
        value = {"a": value} if as_map else [value]
    return value


def mutate_tree(tree, fmt: str, rng: random.Random) -> tuple[str, object]:
    """One change to a parsed document; returns (what, new tree)."""
    slots = _slots(tree)
    if not slots:
        return "replace the document", _zoo(rng, tree)
    container, key, path = rng.choice(slots)
    where = ".".join(map(str, path))
    old = container[key]
    ops = ["type", "type", "drop", "repeat", "rename", "huge", "many", "nest", "copy"]
    if fmt == "yaml":
        ops += ["alias", "bomb"]
    op = rng.choice(ops)
    if op == "type":
        container[key] = _zoo(rng, old)
        return f"{where}: {old!r:.40} -> {container[key]!r:.40}", tree
    if op == "drop":
        del container[key]
        return f"drop {where}", tree
    if op == "repeat":
        if isinstance(container, dict):
            tree = _replace(tree, container,
                            Pairs(list(container.items()) + [(key, _zoo(rng, old))]))
        else:
            container.insert(key, old)
        return f"repeat {where}", tree
    if op == "rename":
        if isinstance(container, dict):
            items = [(near_miss(str(k), rng) if k == key else k, v)
                     for k, v in container.items()]
            tree = _replace(tree, container, dict(items))
            return f"misspell key {where}", tree
        container[key] = near_miss(str(old), rng) if isinstance(old, str) else old
        return f"misspell value {where}", tree
    if op == "huge":
        ints = [(c, k) for c, k, _ in slots
                if isinstance(c[k], int) and not isinstance(c[k], bool)]
        c, k = rng.choice(ints) if ints else (container, key)
        c[k] = rng.choice([10 ** 9, 10 ** 12, 2 ** 31 - 1, 2 ** 32, 2 ** 63, 10 ** 100])
        return f"huge value {c[k]}", tree
    if op == "many":
        n = rng.choice(MANY.get(fmt, MANY[None]))
        unit = (nodes(old) // len(old) if isinstance(old, list) and old else nodes(old)) + 1
        n = max(1, min(n, MAX_NODES // 2 // unit))
        if isinstance(old, list) and old:
            container[key] = (old * (n // len(old) + 1))[:n]
        elif isinstance(old, dict):
            container[key] = {**old, **{f"{near_miss(str(key), rng)}{i}": i
                                        for i in range(min(n, 5000))}}
        else:
            container[key] = [old] * n
        return f"{where}: {n} entries", tree
    if op == "nest":
        depth = rng.choice(DEPTHS[:2])
        container[key] = _nest(old, depth, rng.random() < 0.5)
        return f"{where}: nested {depth} deep", tree
    if op == "copy":
        other_c, other_k, other_path = rng.choice(slots)
        container[key] = copy.deepcopy(other_c[other_k])
        return f"{where} = {'.'.join(map(str, other_path))}", tree
    if op == "alias":
        # the same object in two places: yaml.dump writes an anchor and an alias
        other_c, other_k, _ = rng.choice(slots)
        shared = old if isinstance(old, (list, dict)) else [old]
        container[key] = shared
        other_c[other_k] = shared
        return f"{where}: an alias", tree
    width, depth = rng.choice([(9, 9), (10, 8), (2, 40)])
    container[key] = _alias_bomb(width, depth)
    return f"{where}: alias bomb {width}^{depth}", tree


def _replace(tree, old, new):
    """``tree`` with the container ``old`` inside it (or the root) replaced by ``new``."""
    if old is tree:
        return new
    for c, k, _ in _slots(tree):
        if c[k] is old:
            c[k] = new
            break
    return tree


# ------------------------------------------------------------------ writers
def _pairs(d) -> list:
    return list(d) if isinstance(d, Pairs) else list(d.items())


def write_json(v, rng: random.Random) -> str:
    """JSON of a tree, with Pairs' repeated keys and Python's NaN/Infinity; indented or
    not at random."""
    if nodes(v) > MAX_NODES:
        raise TooLarge
    indent = rng.choice([None, 1])
    out: list[str] = []

    def put(x, level: int):
        nl = "\n" + " " * (level + 1) if indent else ""
        end = "\n" + " " * level if indent else ""
        if isinstance(x, (dict, Pairs)):
            items = _pairs(x)
            out.append("{")
            for i, (k, val) in enumerate(items):
                out.append(("," if i else "") + nl + json.dumps(str(k)) + ": ")
                put(val, level + 1)
            out.append((end if items else "") + "}")
        elif isinstance(x, list):
            out.append("[")
            for i, val in enumerate(x):
                out.append(("," if i else "") + nl)
                put(val, level + 1)
            out.append((end if x else "") + "]")
        else:
            out.append(json.dumps(x))
    _write_deep(put, v, 0)
    return "".join(out)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) \
            else repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if v is None:
        return '""'                                       # TOML has no null
    if isinstance(v, (dict, Pairs)):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml_value(x)}"
                               for k, x in _pairs(v)) + "}"
    return "[" + ", ".join(_toml_value(x) for x in v) + "]"


def write_toml(tree) -> str:
    """TOML of a tree: top-level values, then one [table] per mapping (Pairs' keys may
    repeat)."""
    if nodes(tree) > MAX_NODES:
        raise TooLarge
    if not isinstance(tree, (dict, Pairs)):
        return "value = " + _toml_value(tree) + "\n"
    lines, tables = [], []
    for k, v in _pairs(tree):
        (tables if isinstance(v, (dict, Pairs)) else lines).append((k, v))
    out = [f"{json.dumps(str(k))} = {_toml_value(v)}" for k, v in lines]
    for k, v in tables:
        out.append(f"\n[{json.dumps(str(k))}]")
        out += [f"{json.dumps(str(kk))} = {_toml_value(vv)}" for kk, vv in _pairs(v)]
    return "\n".join(out) + "\n"


def write_yaml(tree, rng: random.Random) -> str:
    """YAML of a tree: PyYAML's safe dumper (shared lists and mappings become anchors and
    aliases) in block or flow style; a tree with repeated keys as JSON (which is YAML)."""
    if _has_pairs(tree):
        return write_json(tree, rng)
    try:
        return _write_deep(lambda: yaml.dump(
            tree, Dumper=_YAML_DUMPER, sort_keys=False, allow_unicode=rng.random() < 0.5,
            width=rng.choice([80, 10 ** 6]), default_flow_style=rng.choice([False, None, True])))
    except yaml.YAMLError:
        return write_json(tree, rng)


def _has_pairs(tree) -> bool:
    """Does the tree hold a Pairs?  Each shared or recursive container is looked at once."""
    seen, stack = set(), [tree]
    while stack:
        x = stack.pop()
        if isinstance(x, Pairs):
            return True
        if not isinstance(x, (dict, list)) or id(x) in seen:
            continue
        seen.add(id(x))
        stack.extend(x.values() if isinstance(x, dict) else x)
    return False


def _write_deep(fn, *args):
    """Run a recursive writer with room for the deepest nesting the mutants make."""
    import sys
    import threading
    result: list = []
    errors: list = []

    def run():
        try:
            result.append(fn(*args))
        except BaseException as e:      # noqa: BLE001 - re-raised in the caller's thread
            errors.append(e)
    old_limit = sys.getrecursionlimit()
    old_stack = threading.stack_size()
    sys.setrecursionlimit(max(old_limit, 4 * DEPTHS[1] + 1000))
    threading.stack_size(256 << 20)
    try:
        t = threading.Thread(target=run)
        t.start()
        t.join()
    finally:
        threading.stack_size(old_stack)
        sys.setrecursionlimit(old_limit)
    if errors:
        raise errors[0]
    return result[0] if result else None


# ------------------------------------------------------------------ the three levels
def _structure(text: str, fmt: str, rng: random.Random) -> tuple[str, str] | None:
    try:
        if fmt == "json":
            tree = json.loads(text)
        elif fmt == "yaml":
            tree = yaml.load(text, Loader=_YAML_LOADER)
        elif fmt == "toml":
            tree = tomllib.loads(text)
        else:
            tree = list(csv.reader(io.StringIO(text)))
    except (ValueError, yaml.YAMLError, RecursionError):
        return None
    if fmt == "csv":
        return _csv(tree, rng)
    what, tree = mutate_tree(tree, fmt, rng)
    try:
        if fmt == "json":
            return what, write_json(tree, rng)
        if fmt == "yaml":
            return what, write_yaml(tree, rng)
        return what, _write_deep(write_toml, tree)
    except (RecursionError, TooLarge):      # a recursive alias or an expanded alias bomb
        return None                         # written as JSON or TOML


def _csv(rows: list[list[str]], rng: random.Random) -> tuple[str, str]:
    op = rng.choice(["cell", "cell", "cell", "row", "rows", "drop row", "column", "header"])
    body = rows[1:] or [[]]
    if op == "cell" and rows:
        r = rng.randrange(len(rows))
        if rows[r]:
            c = rng.randrange(len(rows[r]))
            old = rows[r][c]
            rows[r][c] = rng.choice(NUMBERS + STRINGS[:8] + [near_miss(old, rng),
                                                           "True", "False", "maybe"])
            what = f"cell {r + 1}:{c + 1} {old!r:.20} -> {rows[r][c]!r:.20}"
        else:
            what = "an empty row"
    elif op == "row":
        r = rng.choice(body)
        rows.insert(rng.randrange(1, len(rows) + 1), list(r))
        what = "a row twice"
    elif op == "rows":
        n = rng.choice([1000, 50_000])
        rows += [list(rng.choice(body)) for _ in range(n)]
        what = f"{n} more rows"
    elif op == "drop row" and len(rows) > 1:
        del rows[rng.randrange(len(rows))]
        what = "a row dropped"
    elif op == "column" and rows and rows[0]:
        c = rng.randrange(len(rows[0]))
        extra = rng.random() < 0.5
        for row in rows:
            if extra:
                row.insert(c, "extra")
            elif c < len(row):
                del row[c]
        what = f"column {c + 1} {'added' if extra else 'dropped'}"
    else:
        if rows and rows[0]:
            c = rng.randrange(len(rows[0]))
            rows[0][c] = near_miss(rows[0][c], rng) if rng.random() < 0.5 else rows[0][0]
        what = "a header name changed"
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows(rows)
    return what, out.getvalue()


def _tokens(text: str, fmt: str, rng: random.Random) -> tuple[str, str]:
    lines = text.split("\n")
    op = rng.choice(["swap lines", "delete line", "repeat line", "number", "number",
                     "number", "name", "name", "string", "brackets"])
    if op == "swap lines" and len(lines) > 1:
        i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]
        return f"swap lines {i + 1} and {j + 1}", "\n".join(lines)
    if op == "delete line":
        i = rng.randrange(len(lines))
        del lines[i]
        return f"delete line {i + 1}", "\n".join(lines)
    if op == "repeat line":
        i = rng.randrange(len(lines))
        n = max(1, min(rng.choice([1, 2, 5000]), MAX_TEXT // 2 // (len(lines[i]) + 1)))
        lines[i:i + 1] = [lines[i]] * (n + 1)
        return f"line {i + 1} {n + 1} times", "\n".join(lines)
    if op in ("number", "name", "string"):
        pattern = {"number": _NUMBER, "name": _NAME, "string": _STRING}[op]
        spots = list(pattern.finditer(text))
        if spots:
            m = rng.choice(spots)
            if op == "number":
                new = rng.choice(NUMBERS)
            elif op == "name":
                names = sorted({s.group() for s in spots})
                new = near_miss(m.group(), rng) if rng.random() < 0.8 else rng.choice(names)
            else:
                new = json.dumps(rng.choice(STRINGS))
            return (f"{m.group()!r:.30} at {m.start()} -> {new!r:.30}",
                    text[:m.start()] + new + text[m.end():])
    depth = rng.choice(DEPTHS)
    opener, closer = rng.choice([("[", "]"), ("(", ")"), ("{", "}"), ('{"a":', "}"),
                                 ("{a: ", "}"), ("-(", ")"), ("~", "")])
    at = rng.randrange(len(text) + 1)
    core = rng.choice(["1", "", "x"])
    return (f"{opener}x{depth} at {at}",
            text[:at] + opener * depth + core + closer * depth + text[at:])


def _bytes(data: bytes, rng: random.Random) -> tuple[str, bytes]:
    n = len(data)
    i = rng.randrange(n + 1)
    run = rng.choice([1, 2, 8, 64])
    op = rng.choice(["flip", "insert", "delete", "repeat", "truncate", "latin-1", "nul"])
    if op == "flip" and n:
        i = min(i, n - 1)
        chunk = bytes(b ^ (1 << rng.randrange(8)) for b in data[i:i + run])
        return f"flip bits at {i}", data[:i] + chunk + data[i + len(chunk):]
    if op == "insert":
        junk = rng.choice(ODD_BYTES + [bytes(rng.randrange(256) for _ in range(run))])
        return f"insert {junk!r:.20} at {i}", data[:i] + junk + data[i:]
    if op == "delete":
        return f"delete {run} bytes at {i}", data[:i] + data[i + run:]
    if op == "repeat":
        times = rng.choice([2, 100, 20_000])
        return f"bytes {i}..{i + run} {times} times", data[:i] + data[i:i + run] * times + \
            data[i + run:]
    if op == "truncate":
        return f"cut at {i}", data[:i]
    if op == "latin-1":
        return f"'\\xe9' at {i}", data[:i] + "\u00e9".encode("latin-1") + data[i:]
    return f"NUL at {i}", data[:i] + b"\x00" + data[i:]


# each level's weight per format: byte damage mostly ends at the first check (UTF-8,
# the parser), so it is drawn less often than the levels that reach the validation
LEVELS = {"uc": {"tokens": 3, "bytes": 1}}
LEVELS.update({fmt: {"structure": 4, "tokens": 3, "bytes": 1}
               for fmt in ("json", "yaml", "toml", "csv")})
ORDER = ("structure", "tokens", "bytes")       # a tree is parsed before text is damaged


def mutant(text: str, fmt: str, rng: random.Random) -> tuple[str, bytes]:
    """One to three mutations of ``text`` (a valid file of format ``fmt``), chosen by
    ``rng``; returns (what was done, the mutant's bytes)."""
    assert fmt in FORMATS, fmt
    names, weights = zip(*LEVELS[fmt].items())
    count = rng.choice([1, 1, 1, 2, 2, 3])
    levels = sorted(rng.choices(names, weights, k=count), key=ORDER.index)
    done = []
    data = None
    for level in levels:
        if level == "bytes":
            step, data = _bytes(data if data is not None else text.encode("utf-8"), rng)
        else:
            changed = _structure(text, fmt, rng) if level == "structure" else None
            step, text = changed or _tokens(text, fmt, rng)
        done.append(step)
    if data is None:
        data = text.encode("utf-8", "surrogatepass")
    return "; ".join(done), data

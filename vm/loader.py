"""net.yaml -> :class:`vm.spec.Network`, validated; every error names file, key and line.

Schema: docs/network.md.  Programs are ``.uc`` (compiled on load through
``ucc.frontend.compile_file_cached``, see ucc/cache.py) or ``.ucx`` objects, with paths
relative to the YAML file.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ucc import cache as load_cache
from ucc.backend import objfile
from ucc.diag import (Diagnostic, DiagnosticError, Span, did_you_mean, did_you_mean_file,
                      error)
from ucc.files import FileTooLarge, read_regular
from ucc.policyfile import FEATURES
from ucc.profile import Profile, ProfileError, load_profile

from . import initexpr
from .probes import load_probe
from .program import Program, load_program, resolve_register
from .rule import MAX_EPOCH, MAX_TAU, ORDER, Rule, parse_rule
from .semantics import decay_multiplier
from .spec import (MAX_AGENTS, MAX_INJECTS, MAX_STEPS, Connection, Gating, Init, Inject, Learning, Network,
                   Population, SpikeTrace)
from .yamlnode import Y, compose

MAX_NETWORK_BYTES = 16 << 20     # parsed, YAML takes about 70 bytes of memory per byte

TOP_KEYS = ("profile", "populations", "connections", "gating", "probes", "inject",
            "steps", "seed", "agents", "policy", "description")
POP_KEYS = ("program", "size", "params", "init")
CONN_KEYS = ("from", "to", "type", "weight", "pre", "post", "learning", "name")
CONN_TYPES = ("one_to_one", "dense", "explicit", "ring")
TRACE_KEYS = tuple(f"{n}_{k}" for n in ("x1", "x2", "y1", "y2", "y3")
                   for k in ("impulse", "tau"))
LEARN_KEYS = ("rule", "rounding", "tag", "t_epoch", "delay", "bap") + TRACE_KEYS
MAX_SYNAPSES = 1 << 24
MAX_ARRAY_BYTES = 1 << 30        # a .npy index or weight table beside a network file
MAX_POPULATIONS = 4096
MAX_CONNECTIONS = 16384
MAX_PROBES = 4096


def load_network(path: str | Path, profile: Profile | None = None,
                 include_dirs=()) -> Network:
    """``include_dirs``: the ``-I`` folders where the programs' includes are looked for
    (before ``$UCC_PATH`` and the standard library, ucc.library)."""
    path = Path(path)
    file = str(path)
    try:
        raw = read_regular(path, MAX_NETWORK_BYTES)
    except FileTooLarge:
        raise error("E1100", f"{file}: larger than {MAX_NETWORK_BYTES >> 20} MB: not a "
                             f"network file") from None
    except FileNotFoundError:
        raise error("E1100", f"{file}: no such network file", None,
                    did_you_mean_file(file)) from None
    except OSError as e:
        raise error("E1100", f"{file}: cannot read network file: {e.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise error("E1101", f"{file}: not a YAML network file (not UTF-8 text at byte "
                             f"{e.start})", Span(file, 1, 1)) from None
    if "\x00" in text:
        raise error("E1101", f"{file}: not a YAML network file (binary data)", Span(file, 1, 1))
    return loads_network(text, file, profile, include_dirs)


def loads_network(text: str, file: str = "<net>", profile: Profile | None = None,
                  include_dirs=()) -> Network:
    if len(text) > MAX_NETWORK_BYTES:
        raise error("E1100", f"{file}: larger than {MAX_NETWORK_BYTES >> 20} MB: not a "
                             f"network file")
    root = compose(text, file)
    top = root.fields(("populations",), TOP_KEYS, "a network (a mapping with 'populations')")
    base = Path(file).parent
    if "profile" in top:
        name = top["profile"].string("a profile name or path")
        cand = base / name
        try:
            profile = load_profile(cand if cand.suffix and cand.exists() else name)
        except ProfileError as e:
            raise top["profile"].err("E1110", str(e)) from None
    elif profile is None:
        profile = load_profile("loihi2")
    net = Network(file=file, profile=profile)
    cache: dict[str, Program] = {}
    pops = top["populations"].mapping("a mapping of population names")
    _check_count(top["populations"], len(pops), MAX_POPULATIONS, "populations")
    for name, y in pops.items():
        net.populations[name] = _population(name, y, net, base, cache, include_dirs)
    if not net.populations:
        raise top["populations"].err("E1106", "a network needs at least one population")
    if "connections" in top:
        for y in _items_at_most(top["connections"], MAX_CONNECTIONS, "connections"):
            net.add(_connection(y, net, base))
    if "gating" in top:
        g = top["gating"].fields(("population", "period"), ())
        pop = g["population"].string()
        _pop_or_err(net, pop, g["population"])
        net.gating = Gating(pop, g["period"].integer(1, MAX_STEPS))
    if "probes" in top:
        for y in _items_at_most(top["probes"], MAX_PROBES, "probes"):
            load_probe(y, net)
    if "inject" in top:
        for y in _items_at_most(top["inject"], MAX_INJECTS, "injections"):
            net.injects.append(_inject(y, net))
    if "steps" in top:
        net.steps = top["steps"].integer(0, MAX_STEPS)
    if "seed" in top:
        net.seed = top["seed"].integer(0, (1 << 62))
    if "agents" in top:
        net.agents = top["agents"].integer(1, MAX_AGENTS)
    if "policy" in top:
        net.policy = _policy(top["policy"], net)
    return net


def _check_count(y: Y, count: int, limit: int, what: str) -> None:
    """E1124 when ``y`` holds more than ``limit`` entries: the VM's bound on the
    network's structure, which the generated code and the per-step work grow with."""
    if count > limit:
        raise y.err("E1124", f"{count:,} {what}: more than the {limit:,} a network may have",
                    "docs/network.md lists the limits")


def _items_at_most(y: Y, limit: int, what: str) -> list[Y]:
    """The items of the list ``y``, at most ``limit`` of them (else E1124)."""
    items = y.items()
    _check_count(y, len(items), limit, what)
    return items


# the policy keys naming a population, and the registers vm.policy reads of it
POLICY_POPULATIONS = {"inputs": (), "rate": ("turns", "score", "stop_score"),
                      "score": ("episodes", "total")}
POLICY_ROLES = {"rate": "the rate calculator", "score": "the episode counter"}


def _policy(y: Y, net: Network) -> dict:
    """The policy section as plain values, its keys that vm.policy reads checked (other
    keys are kept for the policy exporter)."""
    pol = y.mapping()
    if "connection" not in pol:
        raise y.err("E1106", "missing key 'connection' (the Q-table)")
    cname = pol["connection"].string()
    names = [c.name for c in net.connections]
    if cname not in names:
        raise pol["connection"].err("E1121", f"no connection named '{cname}'",
                                    did_you_mean(cname, names))
    for key, registers in POLICY_POPULATIONS.items():
        if key in pol:
            pop = _pop_or_err(net, pol[key].string("a population name"), pol[key])
            missing = [r for r in registers if r not in pop.program.reg_index]
            if missing:
                reads = ", ".join(registers[:-1]) + " and " + registers[-1]
                raise pol[key].err("E1140", f"population '{pop.name}' has no register "
                                            f"'{missing[0]}': policy.{key} names "
                                            f"{POLICY_ROLES[key]}, whose {reads} are read")
    if "edges" in pol:
        edges = pol["edges"].items()
        if len(edges) != len(FEATURES):
            raise pol["edges"].err("E1115", f"size mismatch: {len(edges)} parameter "
                                            f"names, a policy has {len(FEATURES)} features "
                                            f"({', '.join(FEATURES)})")
        for e in edges:
            e.string("a parameter name (a feature's lower bin bounds)")
    if "scale" in pol:
        v = pol["scale"].value() if pol["scale"].is_scalar else None
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < 1 << 31:
            raise pol["scale"].err("E1103", f"expected a positive number (4096: 1.0 in "
                                            f"Q12), got {pol['scale'].describe()}")
    if "discretization" in pol:
        name = pol["discretization"].string("a discretization name (paper, tuned)")
        if not name.isidentifier():
            raise pol["discretization"].err("E1103", f"expected a discretization name "
                                                     f"(paper, tuned), got {name!r}")
    return y.value()


# ---------------------------------------------------------------- populations
def _template(y: Y, rel: str) -> Path:
    """The library template ``<NAME>`` names (``ucc new --from NAME``'s programs)."""
    from ucc import library
    name = rel[1:-1] if rel.endswith(">") else rel[1:]
    names = library.template_names()
    if not rel.endswith(">") or name not in names:
        raise y.err("E1111", f"program '{rel}': no such library template",
                    did_you_mean(name, names) or f"templates: {', '.join(names)}")
    return Path(library.template_path(name))


def _program(y: Y, net: Network, base: Path, cache: dict, include_dirs=()) -> Program:
    rel = y.string("a program path (.uc or .ucx), or <TEMPLATE> from the library")
    p = _template(y, rel) if rel.startswith("<") else base / rel
    key = str(p.resolve()) if p.exists() else str(p)
    if key in cache:
        return cache[key]
    if not p.exists():
        raise y.err("E1111", f"program '{rel}' not found (looked for {p})",
                    did_you_mean_file(p, rel))
    try:
        if p.suffix == ".uc":
            try:
                from ucc.frontend import compile_file_cached
            except ImportError:
                raise y.err("E1112", f"cannot compile '{rel}': the .uc front end is not "
                                     "installed; give a compiled .ucx") from None
            obj = compile_file_cached(str(p), net.profile, include_dirs)
        elif p.suffix == ".ucx":
            obj = objfile.load(p)
            if obj.profile != net.profile.name:
                raise y.err("E1113", f"'{rel}' was compiled for profile '{obj.profile}', "
                                     f"the network uses '{net.profile.name}'")
        else:
            raise y.err("E1112", f"program '{rel}' must be a .uc source or a .ucx object")
        prog = load_program(obj, net.profile, str(p))
    except DiagnosticError as e:
        for d in e.diagnostics:
            d.notes.append(f"while loading {y.path} ({y.span})")
        raise
    cache[key] = prog
    return prog


def _population(name: str, y: Y, net: Network, base: Path, cache: dict,
                include_dirs=()) -> Population:
    f = y.fields(("program", "size"), POP_KEYS)
    prog = _program(f["program"], net, base, cache, include_dirs)
    size = f["size"].integer(1, net.profile.neurons_per_core * net.profile.cores_per_chip,
                             "a positive integer")
    pop = Population(name, prog, size)
    for section, kinds in (("params", ("param",)), ("init", ("state", "temp", None))):
        if section not in f:
            continue
        for rname, vy in f[section].mapping().items():
            idx = resolve_register(prog, rname, net.profile)
            kind = prog.reg_kind.get(rname)
            if idx is None or (section == "params" and kind != "param") or \
                    (section == "init" and kind == "param"):
                cands = [n for n, k in prog.reg_kind.items() if k in kinds]
                hint = did_you_mean(rname, cands)
                if idx is not None:
                    hint = (f"'{rname}' is a {kind} register: set it under "
                            f"{'params' if kind == 'param' else 'init'}")
                raise vy.err("E1114", f"program '{prog.name}' has no "
                                      f"{'parameter' if section == 'params' else 'state'} "
                                      f"register '{rname}'", hint)
            pop.init[idx] = _init_value(vy, size, net.profile)
    return pop


def _init_value(y: Y, size: int, profile: Profile) -> Init:
    lo, hi = profile.state_range
    if y.is_seq:
        items = y.items()
        if len(items) != size:
            raise y.err("E1115", f"size mismatch: {len(items)} values for a population of "
                                 f"{size}")
        return Init("list", [v.integer(lo, hi) for v in items])
    v = y.value() if y.is_scalar else None
    if isinstance(v, str):
        try:
            code = initexpr.compile_expr(v)
        except initexpr.InitExprError as e:
            raise error("E1116", f"{y.path}: {e}", y.string_col(e.col)) from None
        return Init("expr", code, v, y.span, y.path)
    return Init("scalar", y.integer(lo, hi, "an integer, a list or an expression string"))


# ---------------------------------------------------------------- connections
def _pop_or_err(net: Network, name: str, y: Y) -> Population:
    if name not in net.populations:
        raise y.err("E1117", f"unknown population '{name}'",
                    did_you_mean(name, net.populations))
    return net.populations[name]


def _endpoint(y: Y, net: Network, direction: str) -> tuple[Population, int]:
    s = y.string("'POP.port'")
    pop_name, dot, port = s.partition(".")
    pop = _pop_or_err(net, pop_name, y)
    ports = pop.program.outputs if direction == "out" else pop.program.inputs
    if not dot:
        if len(ports) == 1:
            return pop, next(iter(ports.values()))
        raise y.err("E1118", f"'{s}': name the {direction}put port as POP.port "
                             f"({', '.join(ports) or 'the program has none'})")
    if port not in ports:
        what = "output" if direction == "out" else "input"
        raise y.err("E1118", f"program '{pop.program.name}' of population '{pop_name}' has no "
                             f"{what} port '{port}'",
                    did_you_mean(port, ports) or f"{what} ports: {', '.join(ports) or 'none'}")
    return pop, ports[port]


def _weight(y: Y, profile: Profile) -> int:
    lo, hi = profile.weight_range
    v = y.value() if y.is_scalar else None
    if isinstance(v, int) and not isinstance(v, bool) and not lo <= v <= hi:
        raise y.err("E1119", f"weight {v} does not fit the {profile.weight_bits}-bit signed "
                             f"weights of the {profile.name} profile ([{lo}, {hi}])")
    return y.integer(lo, hi, "an integer weight")


def _npy(y: Y, base: Path, ndim: int, what: str) -> np.ndarray | None:
    """The integer array of the ``.npy`` file a string value names (relative to the
    network file), or None when ``y`` is not a string: big index and weight tables live
    beside the YAML, in numpy's own format (no pickles)."""
    if not (y.is_scalar and isinstance(y.value(), str)):
        return None
    rel = y.value()
    path = base / rel
    if not rel.endswith(".npy"):
        raise y.err("E1103", f"expected {what} or the path of a .npy file, got {rel!r}")
    try:
        raw = read_regular(path, MAX_ARRAY_BYTES)
    except FileTooLarge:
        raise y.err("E1100", f"{rel}: larger than {MAX_ARRAY_BYTES >> 20} MB") from None
    except FileNotFoundError:
        raise y.err("E1100", f"{rel}: no such file", did_you_mean_file(str(path))) from None
    except OSError as e:
        raise y.err("E1100", f"{rel}: cannot read: {e.strerror}") from None
    a = _npy_array(y, rel, raw, ndim, what)
    if a.dtype.kind == "u" and a.size and int(a.max()) > np.iinfo(np.int64).max:
        k = int(np.argmax(a > np.iinfo(np.int64).max))
        raise y.err("E1107", f"{rel}: element {list(map(int, np.unravel_index(k, a.shape)))} "
                             f"is {int(a.flat[k])}, outside the 64-bit signed range")
    return a.astype(np.int64) if a.dtype == np.uint64 else a


def _npy_array(y: Y, rel: str, raw: bytes, ndim: int, what: str) -> np.ndarray:
    """The array of a .npy file's bytes, read in place: its header checked against the
    bytes that follow it before anything is allocated (a header may claim any shape)."""
    import io

    from numpy.lib import format as npy
    f = io.BytesIO(raw)
    try:
        version = npy.read_magic(f)
        header = {(1, 0): npy.read_array_header_1_0, (2, 0): npy.read_array_header_2_0}.get(
            version)
        if header is None:
            raise ValueError(f"format version {version[0]}.{version[1]} is not supported")
        try:
            shape, fortran, dtype = header(f, max_header_size=10000)
        except TypeError:                  # numpy before 1.24: no max_header_size
            shape, fortran, dtype = header(f)
    except (ValueError, OSError, EOFError, SyntaxError) as e:
        raise y.err("E1101", f"{rel}: not a .npy array file ({e})") from None
    if dtype.kind not in "iu" or len(shape) != ndim:
        raise y.err("E1103", f"{rel}: expected a {ndim}-D integer array ({what}), got "
                             f"{len(shape)}-D {dtype}")
    count = 1
    for n in shape:
        count *= int(n)
    if count * dtype.itemsize != len(raw) - f.tell():
        raise y.err("E1101", f"{rel}: not a .npy array file (its header says "
                             f"{' x '.join(map(str, shape)) or 'a scalar'} of {dtype}, "
                             f"{count * dtype.itemsize:,} bytes; {len(raw) - f.tell():,} "
                             f"follow)")
    a = np.frombuffer(raw, dtype=dtype, count=count, offset=f.tell())
    return a.reshape(shape, order="F" if fortran else "C")


def _npy_range(y: Y, a: np.ndarray, lo: int, hi: int, code: str = "E1107") -> np.ndarray:
    """``a``, or a diagnostic naming its first element outside [lo, hi]."""
    if a.size and (a.min() < lo or a.max() > hi):
        k = int(np.argmax((a < lo) | (a > hi)))
        at = np.unravel_index(k, a.shape)
        raise y.err(code, f"{y.value()}: element {list(map(int, at))} is {int(a.flat[k])}, "
                          f"outside [{lo}, {hi}]")
    return a


def _weights_list(y: Y, n: int, profile: Profile, what: str) -> list[int]:
    items = y.items()
    if len(items) != n:
        raise y.err("E1115", f"size mismatch: {len(items)} weights, {what} needs {n}")
    return [_weight(v, profile) for v in items]


def _index_set(y: Y, pop: Population, base: Path) -> list[int]:
    a = _npy(y, base, 1, "a list of neuron indices")
    idx = [v.integer(0, pop.size - 1) for v in y.items()] if a is None else \
        _npy_range(y, a, 0, pop.size - 1).tolist()
    if len(set(idx)) != len(idx):
        raise y.err("E1122", "an index is listed twice")
    return idx


def _explicit_lists(f: dict, pre: Population, post: Population, prof: Profile,
                    W: np.ndarray, M: np.ndarray) -> None:
    """An explicit connection whose ``pre`` and ``post`` are YAML lists."""
    pres, posts, wy = f["pre"].items(), f["post"].items(), f["weight"]
    if len(pres) != len(posts):
        raise f["post"].err("E1115", f"size mismatch: {len(pres)} pre indices, "
                                     f"{len(posts)} post indices")
    ws = _weights_list(wy, len(pres), prof, "the index lists") if wy.is_seq \
        else [_weight(wy, prof)] * len(pres)
    for py, qy, w in zip(pres, posts, ws):
        i = py.integer(0, pre.size - 1)
        j = qy.integer(0, post.size - 1)
        if M[j, i]:
            raise qy.err("E1122", f"synapse {i} -> {j} is listed twice")
        W[j, i] = w
        M[j, i] = True


def _explicit_arrays(f: dict, arrays: list, pre: Population, post: Population, base: Path,
                     prof: Profile, W: np.ndarray, M: np.ndarray) -> None:
    """An explicit connection whose ``pre`` and ``post`` are .npy index arrays (both must
    be; ``weight`` an integer, a list or a .npy array of the same length)."""
    for k, a in zip(("pre", "post"), arrays):
        if a is None:
            raise f[k].err("E1103", f"'{k}' must be a .npy file too when the other index "
                                    f"list is one")
    pi = _npy_range(f["pre"], arrays[0], 0, pre.size - 1)
    qi = _npy_range(f["post"], arrays[1], 0, post.size - 1)
    if len(pi) != len(qi):
        raise f["post"].err("E1115", f"size mismatch: {len(pi)} pre indices, {len(qi)} post "
                                     f"indices")
    wy = f["weight"]
    wa = _npy(wy, base, 1, "one weight per pair")
    if wa is None and wy.is_seq:
        wa = np.asarray(_weights_list(wy, len(pi), prof, "the index lists"), dtype=np.int64)
    if wa is None:
        w = _weight(wy, prof)
    else:
        if len(wa) != len(pi):
            raise wy.err("E1115", f"size mismatch: {len(wa)} weights, the index lists "
                                  f"need {len(pi)}")
        w = _npy_range(wy, wa, *prof.weight_range, "E1119")
    M[qi, pi] = True
    if int(M.sum()) != len(pi):             # a pair listed twice: find the first one
        flat = qi.astype(np.int64) * pre.size + pi
        _, first, counts = np.unique(flat, return_index=True, return_counts=True)
        k = int(np.sort(first[counts > 1])[0])
        again = int(np.argmax(flat[k + 1:] == flat[k])) + k + 1
        raise f["post"].err("E1122", f"synapse {int(pi[k])} -> {int(qi[k])} is listed twice "
                                     f"(pairs {k} and {again})")
    W[qi, pi] = w


def _connection(y: Y, net: Network, base: Path) -> Connection:
    f = y.fields(("from", "to", "type"), CONN_KEYS, "a connection mapping")
    pre, pre_port = _endpoint(f["from"], net, "out")
    post, post_port = _endpoint(f["to"], net, "in")
    ctype = f["type"].string()
    if ctype not in CONN_TYPES:
        raise f["type"].err("E1105", f"unknown connection type '{ctype}'",
                            did_you_mean(ctype, CONN_TYPES) or
                            f"types: {', '.join(CONN_TYPES)}")
    prof = net.profile
    if post.size * pre.size > MAX_SYNAPSES:
        raise f["to"].err("E1123", f"connection of {pre.size} x {post.size} synapses is too "
                                   f"large for the VM's dense synapse store "
                                   f"(at most {MAX_SYNAPSES})")
    W = np.zeros((post.size, pre.size), dtype=np.int64)
    M = np.zeros((post.size, pre.size), dtype=bool)
    for k in ("pre", "post"):
        if k in f and ctype not in ("explicit", "dense"):
            raise f[k].err("E1105", f"'{k}' lists belong to types dense and explicit")
    wy = f.get("weight")
    if ctype in ("one_to_one", "ring", "dense", "explicit") and wy is None:
        raise y.err("E1106", "missing key 'weight'")
    if ctype == "one_to_one":
        if pre.size != post.size:
            raise f["to"].err("E1115", f"size mismatch: one_to_one from '{pre.name}' "
                                       f"({pre.size}) to '{post.name}' ({post.size})")
        ws = _weights_list(wy, pre.size, prof, "one_to_one") if wy.is_seq \
            else [_weight(wy, prof)] * pre.size
        idx = np.arange(pre.size)
        W[idx, idx] = ws
        M[idx, idx] = True
    elif ctype == "ring":
        if pre is not post:
            raise f["to"].err("E1115", "a ring connects a population to itself")
        w = _weight(wy, prof)
        idx = np.arange(pre.size)
        W[(idx + 1) % pre.size, idx] = w
        M[(idx + 1) % pre.size, idx] = True
    elif ctype == "dense":
        # all pairs of the listed pre and post neurons (default: all of them)
        pi = _index_set(f.get("pre"), pre, base) if "pre" in f else list(range(pre.size))
        qi = _index_set(f.get("post"), post, base) if "post" in f else list(range(post.size))
        wa = _npy(wy, base, 2, "a (post, pre) weight matrix")
        if wa is not None:
            if wa.shape != (len(qi), len(pi)):
                raise wy.err("E1115", f"size mismatch: {wy.value()} is {wa.shape[0]} x "
                                      f"{wa.shape[1]}, the matrix is (post, pre) = "
                                      f"({len(qi)}, {len(pi)})")
            W[np.ix_(qi, pi)] = _npy_range(wy, wa, *prof.weight_range, "E1119")
        elif wy.is_seq:
            rows = wy.items()
            if len(rows) != len(qi):
                raise wy.err("E1115", f"size mismatch: {len(rows)} rows, the matrix is "
                                      f"(post, pre) = ({len(qi)}, {len(pi)})")
            for j, row in zip(qi, rows):
                W[j, pi] = _weights_list(row, len(pi), prof, f"a row of '{post.name}'")
        else:
            W[np.ix_(qi, pi)] = _weight(wy, prof)
        M[np.ix_(qi, pi)] = True
    else:  # explicit
        for k in ("pre", "post"):
            if k not in f:
                raise y.err("E1106", f"missing key '{k}' (explicit connections list "
                                     f"pre and post indices)")
        arrays = [_npy(f[k], base, 1, "a list of neuron indices") for k in ("pre", "post")]
        if any(a is not None for a in arrays):
            _explicit_arrays(f, arrays, pre, post, base, prof, W, M)
        else:
            _explicit_lists(f, pre, post, prof, W, M)
    name = f["name"].string() if "name" in f else f"{pre.name}->{post.name}#{len(net.connections)}"
    if "name" in f and any(c.name == name for c in net.connections):
        raise f["name"].err("E1122", f"connection name '{name}' is used twice")
    conn = Connection(name, pre.name, pre_port, post.name, post_port, W, M)
    if "learning" in f:
        conn.learning = _learning(f["learning"], prof, post)
    return conn


def _learning(y: Y, prof: Profile, post: Population) -> Learning:
    f = y.fields(("rule",), LEARN_KEYS)
    rules = []
    ry = f["rule"]
    pieces: list[tuple[Y, str, int]] = []
    for item in (ry.items() if ry.is_seq else [ry]):
        text = item.string("a rule string such as 'dw = 2^-1*x0*t'")
        start = 0
        for part in text.replace("\n", ";").split(";"):
            if part.strip():
                pieces.append((item, part, start))
            start += len(part) + 1
    seen = set()
    for item, part, start in pieces:
        try:
            rule = _parse_rule(part, prof,
                               lambda i, item=item, start=start: _rule_span(item, start + i))
        except DiagnosticError as e:
            for d in e.diagnostics:
                d.message = f"{item.path}: {d.message}"
            raise
        if rule.target in seen:
            raise error("E1402", f"{item.path}: two rules for d{rule.target}",
                        _rule_span(item, start))
        seen.add(rule.target)
        rules.append(rule)
    rules.sort(key=lambda r: ORDER[r.target])          # tag, then delay, then weight
    rounding = "nearest"
    if "rounding" in f:
        rounding = f["rounding"].string()
        if rounding not in ("nearest", "stochastic"):
            raise f["rounding"].err("E1105", f"unknown rounding '{rounding}'",
                                    did_you_mean(rounding, ("nearest", "stochastic")) or
                                    "use nearest or stochastic")
    lo, hi = prof.tag_range
    tag = f["tag"].integer(lo, hi) if "tag" in f else 0
    lr = Learning(rules, rounding, tag)
    if "delay" in f:
        lr.delay_init = f["delay"].integer(0, (1 << prof.delay_bits) - 1)
    if "t_epoch" in f:
        lr.t_epoch = f["t_epoch"].integer(1, MAX_EPOCH)
    _spike_traces(f, y, lr, prof, post)
    epochs = sorted({k for r in rules for k in r.epochs()})
    if len(epochs) > 1:
        raise y.err("E1404", f"the rules read {' and '.join(f'u{k}' for k in epochs)}: one "
                             f"connection's rules keep one epoch decimation (Lava's "
                             f"decimate_exponent)", "use the same uK in every product")
    return lr


def _spike_traces(f: dict, y: Y, lr: Learning, prof: Profile, post: Population) -> None:
    """The traces the learning engine keeps (x1, x2, and each yK with an impulse or a
    tau), and the post port whose sends are the post-synaptic spikes (y0)."""
    top = (1 << prof.trace_bits) - 1
    for name in ("x1", "x2", "y1", "y2", "y3"):
        keys = [f"{name}_impulse", f"{name}_tau"]
        if not any(k in f for k in keys):
            continue
        if name[0] == "y" and int(name[1:]) > prof.traces:
            raise f[keys[0] if keys[0] in f else keys[1]].err(
                "E1403", f"trace {name} does not exist: the {prof.name} profile has "
                         f"y1..y{prof.traces}")
        impulse = f[keys[0]].integer(0, top, f"an integer impulse in [0, {top}]") \
            if keys[0] in f else 0
        tau = f[keys[1]].integer(0, MAX_TAU, f"an integer time constant in [0, {MAX_TAU}]") \
            if keys[1] in f else 0
        lr.spike_traces[name] = SpikeTrace(impulse, tau, decay_multiplier(tau))
    reads = lr.reads()
    for name in ("x1", "x2"):
        if name in reads and name not in lr.spike_traces:
            raise f["rule"].err("E1403", f"the rule reads the pre-synaptic trace {name}, "
                                         f"which has no {name}_impulse or {name}_tau",
                                f"give {name}_impulse (its rise on a pre-synaptic spike) "
                                f"and {name}_tau (its decay time constant)")
    outs = post.program.outputs
    needs_bap = "y0" in reads or bool(lr.y_traces)
    if "bap" in f:
        port = f["bap"].string("the post program's output port whose spikes are y0")
        if port not in outs:
            raise f["bap"].err("E1403", f"program '{post.program.name}' of population "
                                        f"'{post.name}' has no output port '{port}'",
                               did_you_mean(port, outs) or
                               f"output ports: {', '.join(outs) or 'none'}")
        lr.post_port = outs[port]
    elif needs_bap:
        what = "y0" if "y0" in reads else f"the spike-driven trace {lr.y_traces[0]}"
        if len(outs) != 1:
            raise y.err("E1403", f"the rules need the post-synaptic spikes ({what}), and "
                                 f"program '{post.program.name}' has "
                                 f"{len(outs) or 'no'} output ports",
                        f"name the port with 'bap: PORT' ({', '.join(outs)})" if outs else
                        "the post program must send on an output port")
        lr.post_port = next(iter(outs.values()))


def _parse_rule(text: str, prof: Profile, span_of) -> Rule:
    """``parse_rule`` through the start-up cache (ucc/cache.py); errors are never stored."""
    k = load_cache.key("rule", load_cache.profile_fingerprint(prof), text)
    rule = load_cache.load("rule", k)
    if isinstance(rule, Rule) and rule.text == text:
        return rule
    rule = parse_rule(text, prof, span_of)
    load_cache.store("rule", k, rule)
    return rule


def _rule_span(item: Y, index: int) -> Span:
    return item.string_col(index)


def _inject(y: Y, net: Network) -> Inject:
    f = y.fields(("step", "to", "value"), ("neurons",))
    pop, port = _endpoint(f["to"], net, "in")
    lo, hi = net.profile.state_range
    neurons = None
    if "neurons" in f:
        neurons = [v.integer(0, pop.size - 1) for v in f["neurons"].items()]
    return Inject(f["step"].integer(0, MAX_STEPS - 1), pop.name, port, neurons,
                  f["value"].integer(lo, hi))


__all__ = ["load_network", "loads_network", "Diagnostic"]

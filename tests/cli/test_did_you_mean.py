"""Every "did you mean" of ucc and the VM names each suggestion once.

* Every call of ``ucc.diag.did_you_mean`` / ``did_you_mean_file`` in ucc and vm (found by
  reading the sources) is driven by one of :data:`DRIVERS`, with an input whose
  candidates hold duplicates or near-duplicates where the site can have them (a fn
  parameter shadowing a state, 'end' both a mnemonic and a keyword, a folder searched
  twice, a key both required and optional); ``test_every_site_is_driven`` fails for a
  new site no driver reaches.
* Each driver must produce its suggestion, and no diagnostic may name a suggestion twice.
* No other code writes "did you mean" (so no note bypasses the de-duplication).
"""
from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

from ucc.diag import DiagnosticError, render
from ucc.profile import default_profile

ROOT = Path(__file__).resolve().parents[2]
FUNCS = ("did_you_mean", "did_you_mean_file")
DEFINED_IN = ROOT / "ucc" / "diag.py"
# modules that write a "did you mean" of their own: one fixed suggestion each
OWN_TEXT = {"ucc/cli/kinds.py": "the one command that takes a file of that kind"}


def _modules():
    for pkg in ("ucc", "vm"):
        yield from sorted((ROOT / pkg).rglob("*.py"))


def call_sites() -> set[tuple[str, int, int]]:
    """(file relative to the root, first line, last line) of every call."""
    out = set()
    for f in _modules():
        if f == DEFINED_IN:
            continue
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and \
                    node.func.id in FUNCS:
                out.add((str(f.relative_to(ROOT)), node.lineno, node.end_lineno))
    return out


SUGGESTION = re.compile(r"did you mean ((?:'[^']*'(?: or )?)+)\?")


def assert_each_once(text: str) -> None:
    for m in SUGGESTION.finditer(text):
        names = re.findall(r"'([^']*)'", m.group(1))
        assert len(names) == len(set(names)), f"a suggestion twice: {m.group(0)}"


# ---------------------------------------------------------------- inputs
SRC = """\
out spike
out spikes
state count = 0
send(spike, count)
"""
DST = """\
in drive
out echo
param gain = 1
state held = 0
held = drive + gain
send(echo, held)
"""
NET = """\
populations:
  Src: {{program: src.uc, size: 2}}
  Dst: {{program: dst.uc, size: 2}}
connections:
  - {{name: qtable, from: Src.spike, to: Dst.drive, type: dense, weight: 1,
     learning: {{rule: "dw = x0"}}}}
{extra}
"""
FN_SHADOW = """\
state count = 0
inline fn bump(count) {{
    {body}
    return count
}}
count = bump(1)
"""


def _files(tmp: Path) -> Path:
    (tmp / "src.uc").write_text(SRC)
    (tmp / "dst.uc").write_text(DST)
    (tmp / "lib.uc").write_text("const K = 1\n")
    return tmp


def _diags(fn) -> str:
    try:
        fn()
    except DiagnosticError as e:
        return "\n".join(render(d) for d in e.diagnostics)
    except Exception as e:                # KeyError, PolicyError, ProbeError, ...
        return " ".join(str(a) for a in e.args) + " " + " ".join(getattr(e, "notes", []))
    raise AssertionError("no error")


def uc(text: str):
    def run(tmp: Path) -> str:
        from ucc.frontend import compile_file
        p = _files(tmp) / "p.uc"
        p.write_text(text)
        return _diags(lambda: compile_file(str(p), default_profile()))
    return run


def net(extra: str = "", net_text: str | None = None):
    def run(tmp: Path) -> str:
        from vm.loader import load_network
        p = _files(tmp) / "net.yaml"
        p.write_text(net_text if net_text is not None else NET.format(extra=extra))
        return _diags(lambda: load_network(p))
    return run


def on_net(call):
    """``call(network)`` on the network of NET."""
    def run(tmp: Path) -> str:
        from vm.loader import load_network
        p = _files(tmp) / "net.yaml"
        p.write_text(NET.format(extra=""))
        network = load_network(p)
        return _diags(lambda: call(network))
    return run


def cli(*argv: str):
    def run(tmp: Path) -> str:
        from tests.support.golden import run_cli
        r = run_cli([a.replace("TMP", str(_files(tmp))) for a in argv])
        assert r.exit_code == 1, r.output
        return r.output
    return run


def in_tmp(call, *files: str):
    """``call(tmp)`` with the named empty files in tmp."""
    def run(tmp: Path) -> str:
        for f in files:
            (tmp / f).write_text("")
        return _diags(lambda: call(tmp))
    return run


def include_twice(tmp: Path) -> str:
    """An include whose folder is also on the search path: every candidate twice."""
    import os
    (tmp / "fixed.uc").write_text("const K = 1\n")
    old = os.environ.get("UCC_PATH")
    os.environ["UCC_PATH"] = str(tmp)
    try:
        return uc('include "fixd.uc"\n')(tmp)
    finally:
        if old is None:
            del os.environ["UCC_PATH"]
        else:
            os.environ["UCC_PATH"] = old


def _probe(*args):
    from vm.probes import connection_probe, resolve
    return (lambda n: connection_probe(n, *args)) if len(args) == 2 else \
        (lambda n: resolve(n, args[0]))


def _spec_probe(key):
    from vm.spec import resolve_probe
    return lambda n: resolve_probe(n, key)


def _load_object(tmp):
    from ucc.backend.objfile import load
    load(tmp / "gat.ucx")


def _read_policy(tmp):
    from ucc.policyfile import read
    read(tmp / "polcy.json")


def _profile_name(tmp):
    from ucc.profile import load_profile
    load_profile("loihi")


def _profile_file(tmp):
    from ucc.profile import load_profile
    load_profile(tmp / "chp.toml")


def _npy_table(tmp):
    from vm.loader import load_network
    p = _files(tmp) / "net.yaml"
    p.write_text(NET.format(extra="").replace("weight: 1,", "weight: weigts.npy,"))
    load_network(p)


# id -> (driver, the suggestion it must produce)
DRIVERS = {
    # the .uc front end
    "assign-unknown-name": (uc(FN_SHADOW.format(body="cont = 1")), "'count'"),
    "read-unknown-name": (uc(FN_SHADOW.format(body="let t = cont")), "'count'"),
    "raw-unknown-register": (uc(FN_SHADOW.format(body="addi cont, count, 1")), "'count'"),
    "unknown-output-port": (uc("out spike\nout spikes\nsend(spke, 1)\n"), "'spike'"),
    "unknown-input-port": (uc("in drive\nstate x = 0\nrdin x, driv\n"), "'drive'"),
    "unknown-function-stmt": (uc("mins(1, 2)\n"), "'min'"),
    "unknown-function-expr": (uc("state x = 0\nx = mins(1, 2)\n"), "'min'"),
    "unknown-mnemonic": (uc("state x = 0\nedn\n"), "'end'"),
    "unexpanded-fn": (uc("state count = 0\ninline fn f(count) {\n  let t = mins(1, 2)\n"
                         "  edn\n  return cont\n}\n"), "'end'"),
    "undefined-label": (uc("state x = 0\nbz x, skp\nx = 1\nskip:\n"), "'skip'"),
    "misspelled-keyword": (uc("stat v: 0..10 = 0\n"), "'state'"),
    "misspelled-keyword-after-fn": (uc("inlne fn f(a) {\n  return a\n}\n"), "'inline'"),
    "keyword-expected": (uc("state v = 0\nif v > 1 {\n  v = 0\n} esle {\n  v = 1\n}\n"),
                         "'else'"),
    "include-searched-twice": (include_twice, "'fixed.uc'"),
    # files and the command line
    "missing-source": (cli("compile", "TMP/sr.uc"), "'TMP/src.uc'"),
    "missing-policy-cli": (lambda tmp: (tmp / "policy.json").write_text("{}") and
                           cli("eval", "TMP/polcy.json")(tmp), "'TMP/policy.json'"),
    "builtin-network": (cli("run", "qlern"), "'qlearn'"),
    "builtin-program": (cli("compile", "programs/gat.uc"), "'programs/gate.uc'"),
    "missing-object": (in_tmp(_load_object, "gate.ucx"), "'TMP/gate.ucx'"),
    "missing-policy": (in_tmp(_read_policy, "policy.json"), "'TMP/policy.json'"),
    "missing-profile-name": (in_tmp(_profile_name), "'loihi2'"),
    "missing-profile-file": (in_tmp(_profile_file, "chip.toml"), "'TMP/chip.toml'"),
    "explain-unknown-code": (cli("explain", "E010"), "'E0910'"),
    "new-unknown-template": (cli("new", "cell", "-o", "TMP/cell.uc", "--from", "lifx"),
                             "did you mean"),
    "experiment-cpu-switch": (cli("experiment", "--out", "TMP/run", "--cpu", "erly_stop=off"),
                              "'early_stop'"),
    # network files
    "missing-network": (in_tmp(lambda t: __import__("vm.loader").loader.load_network(
        t / "nett.yaml"), "net.yaml"), "'TMP/net.yaml'"),
    "missing-program": (net(net_text="populations:\n  A: {program: sr.uc, size: 1}\n"),
                        "'src.uc'"),
    "missing-npy-table": (in_tmp(_npy_table, "weights.npy"), "'TMP/weights.npy'"),
    "program-template": (net(net_text="populations:\n  A: {program: <lfi>, size: 1}\n"),
                         "'lif'"),
    "top-level-key": (net(net_text="populatons:\n  A: {program: src.uc, size: 1}\n"),
                      "'populations'"),
    "init-register": (net(net_text="populations:\n  D: {program: dst.uc, size: 1, "
                                   "init: {helld: 1}}\n"), "'held'"),
    "unknown-population": (net(net_text=NET.format(extra="").replace("from: Src.",
                                                                     "from: Srcc.")),
                           "'Src'"),
    "unknown-port": (net(net_text=NET.format(extra="").replace("Dst.drive", "Dst.driv")),
                     "'drive'"),
    "connection-type": (net(net_text=NET.format(extra="").replace("dense", "dens")),
                        "'dense'"),
    "learning-rounding": (net(net_text=NET.format(extra="").replace(
        '"dw = x0"', '"dw = x0", rounding: nearst')), "'nearest'"),
    "learning-bap": (net(net_text=NET.format(extra="").replace(
        '"dw = x0"', '"dw = x0", bap: ech')), "'echo'"),
    "rule-target": (net(net_text=NET.format(extra="").replace("dw = x0", "dww = x0")),
                    "'dw'"),
    "rule-variable": (net(net_text=NET.format(extra="").replace("dw = x0", "dw = xx0")),
                      "did you mean"),
    "policy-connection": (net("policy: {connection: qtabel}"), "'qtable'"),
    "probe-population": (on_net(_spec_probe("Srcc.count")), "'Src'"),
    "probe-register": (on_net(_spec_probe("Src.cont")), "'count'"),
    "probe-connection": (on_net(_probe("qtabel", "w")), "'qtable'"),
    "probe-connection-var": (on_net(_probe("qtable", "ww")), "'w'"),
    "probe-no-dot": (on_net(_probe("Srcc")), "'Src'"),
    "probe-unknown": (on_net(_probe("Srcc.count")), "'Src'"),
}


@pytest.mark.parametrize("name", DRIVERS)
def test_suggested_once(name, tmp_path):
    drive, want = DRIVERS[name]
    text = drive(tmp_path).replace(str(tmp_path), "TMP")
    assert want in text and "did you mean" in text, text
    assert_each_once(text)


def test_every_site_is_driven(tmp_path, monkeypatch):
    import ucc.diag as diag
    hit: set[tuple[str, int]] = set()

    def spy(fn):
        def wrapper(*a, **k):
            f = sys._getframe(1)
            hit.add((f.f_code.co_filename, f.f_lineno))
            return fn(*a, **k)
        return wrapper

    originals = {n: getattr(diag, n) for n in FUNCS}
    for mod in list(sys.modules.values()):
        for n, fn in originals.items():
            if getattr(mod, "__name__", "").split(".")[0] in ("ucc", "vm") and \
                    getattr(mod, n, None) is fn:
                monkeypatch.setattr(mod, n, spy(fn))
    for i, (drive, _) in enumerate(DRIVERS.values()):
        d = tmp_path / str(i)
        d.mkdir()
        drive(d)
    reached = {(str(Path(f).resolve().relative_to(ROOT)), line) for f, line in hit
               if Path(f).resolve().is_relative_to(ROOT)}
    missed = sorted((f, a) for f, a, b in call_sites()
                    if not any(g == f and a <= line <= b for g, line in reached))
    assert not missed, f"did-you-mean sites no driver reaches: {missed}"


def test_no_other_code_writes_did_you_mean():
    for f in _modules():
        rel = str(f.relative_to(ROOT))
        if f == DEFINED_IN or rel in OWN_TEXT:
            continue
        tree = ast.parse(f.read_text(encoding="utf-8"))
        docs = {id(n.value) for n in ast.walk(tree) if isinstance(n, ast.Expr)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and \
                    id(node) not in docs:
                assert "did you mean" not in node.value.lower(), \
                    f"{rel}:{node.lineno} writes its own 'did you mean'"

"""The import rules of docs/architecture.md, checked on the source tree.

Every ``import`` of every module of ``ucc`` and ``vm`` counts, at module level or inside a
function (an import hidden in a function to dodge a circle is still a circle):

* no import circles;
* the compiler half (COMPILER) never imports ``vm`` nor the command and application
  layers above it;
* ``vm`` imports only the compiler half of ``ucc`` (no command or application layer);
* nothing but the ``ucc`` command itself imports the command layer ``ucc.cli``;
* no module imports a ``_private`` name of another module.

``python -m tests.test_architecture [ROOT]`` prints the graph's circles and the imports
that break a rule, for any checkout.
"""
from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# the layers, lowest first (docs/architecture.md); every module of ucc and vm is in one
COMPILER = ("ucc.syntax", "ucc.lower", "ucc.isa", "ucc.check", "ucc.lint", "ucc.analysis",
            "ucc.backend", "ucc.ir", "ucc.profile", "ucc.diag", "ucc.frontend",
            "ucc.atomic", "ucc.files", "ucc.cache", "ucc.paths", "ucc.docgen", "ucc.starter",
            "ucc.codes", "ucc.policyfile", "ucc.library", "ucc.editor", "ucc.builtin",
            "ucc.status")
VM = ("vm",)
APPS = ("ucc", "ucc.envs", "ucc.fixedpoint", "ucc.baseline", "ucc.experiment",
        "ucc.discretization")
COMMANDS = ("ucc.cli", "ucc.boot", "ucc.__main__")


def modules(root: Path = ROOT) -> dict[str, Path]:
    """Dotted module name -> file, for every module of ucc and vm."""
    out = {}
    for pkg in ("ucc", "vm"):
        for f in sorted((root / pkg).rglob("*.py")):
            parts = list(f.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = f
    return out


def imports(root: Path = ROOT) -> dict[str, list[tuple[str, list[str], int]]]:
    """module -> [(imported module, names taken from it, line)] for project modules."""
    mods = modules(root)
    graph: dict[str, list] = {m: [] for m in mods}
    for mod, f in mods.items():
        is_pkg = f.name == "__init__.py"
        tree = ast.parse(f.read_text(encoding="utf-8"), str(f))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.split(".")[0] in ("ucc", "vm"):
                        graph[mod].append((_known(a.name, mods), [], node.lineno))
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    base = base[:len(base) - (node.level - 1)]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                if target.split(".")[0] not in ("ucc", "vm"):
                    continue
                names = [a.name for a in node.names]
                sub = [n for n in names if f"{target}.{n}" in mods]
                rest = [n for n in names if f"{target}.{n}" not in mods]
                for n in sub:                      # from pkg import module
                    graph[mod].append((f"{target}.{n}", [], node.lineno))
                if rest:
                    graph[mod].append((_known(target, mods), rest, node.lineno))
    return graph


def _known(name: str, mods) -> str:
    while name not in mods and "." in name:
        name = name.rsplit(".", 1)[0]
    return name


def circles(graph) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w, _, _ in graph.get(v, ()):
            if w == v or w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def broken_rules(graph) -> list[str]:
    """Every import that breaks a layering or privacy rule, as 'module:line -> target'."""
    bad = []
    for mod, edges in sorted(graph.items()):
        for target, names, line in edges:
            where = f"{mod}:{line} -> {target}"
            if layer(mod) == "compiler" and layer(target) != "compiler":
                bad.append(f"{where} (the compiler half imports a higher layer)")
            if layer(mod) == "vm" and layer(target) not in ("compiler", "vm"):
                bad.append(f"{where} (vm imports above the compiler half)")
            if layer(target) == "commands" and layer(mod) != "commands":
                bad.append(f"{where} (only the command imports the command layer)")
            private = [n for n in names if n.startswith("_") and not n.startswith("__")]
            if private and target != mod:
                bad.append(f"{where} imports private {', '.join(private)}")
    return bad


def layer(mod: str) -> str | None:
    """The layer a module belongs to (the longest matching prefix), or None."""
    best = None
    for name, prefixes in (("compiler", COMPILER), ("vm", VM), ("apps", APPS),
                           ("commands", COMMANDS)):
        for p in prefixes:
            if (mod == p or mod.startswith(p + ".")) and (best is None or len(p) > len(best[1])):
                best = (name, p)
    return best[0] if best else None


def test_every_module_has_a_layer():
    assert [m for m in modules() if layer(m) is None] == []


def test_no_import_circles():
    assert circles(imports()) == []


def test_layering_and_privacy():
    assert broken_rules(imports()) == []


def test_the_checker_sees_imports_inside_functions(tmp_path):
    """The rules are not vacuous: a lazy import that closes a circle is found."""
    for pkg, body in (("ucc", "def f():\n    from vm import b\n"),
                      ("vm", "from ucc import a\nfrom ucc.a import _hidden\n")):
        (tmp_path / pkg).mkdir()
        (tmp_path / pkg / "__init__.py").write_text("")
    (tmp_path / "ucc" / "a.py").write_text("def f():\n    from vm import b\n_hidden = 1\n")
    (tmp_path / "vm" / "b.py").write_text("from ucc import a\nfrom ucc.a import _hidden\n")
    g = imports(tmp_path)
    assert circles(g) == [["ucc.a", "vm.b"]]
    bad = broken_rules(g)
    assert any("private _hidden" in b for b in bad)


if __name__ == "__main__":
    root = Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else ROOT
    g = imports(root)
    print(f"{len(g)} modules, {sum(len(e) for e in g.values())} imports")
    for c in circles(g):
        print("circle:", " <-> ".join(c))
    for b in broken_rules(g):
        print("rule:", b)

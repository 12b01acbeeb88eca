"""The one registry of codes (ucc/codes.py), the sources and docs/diagnostics.md agree.

* every code a source file of ucc or vm emits (a ``"E0123"``/``"W0123"`` literal) is
  registered, and every registered code is emitted by the part of ucc it names;
* every registered code has an entry in docs/diagnostics.md (what ``ucc explain``
  prints), and every code that page mentions is registered.
"""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from ucc.cli.explain import explain_text
from ucc.codes import CODES, emitted_by

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "diagnostics.md"
REGISTRY = ROOT / "ucc" / "codes.py"
LITERAL = re.compile(r'"([EW]\d{4})"')


def _sources() -> dict[str, str]:
    """Dotted module name -> text, for every module of ucc and vm but the registry."""
    out = {}
    for pkg in ("ucc", "vm"):
        for f in sorted((ROOT / pkg).rglob("*.py")):
            if f == REGISTRY:
                continue
            parts = list(f.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = f.read_text(encoding="utf-8")
    return out


def test_codes_are_well_formed():
    for code, c in CODES.items():
        assert re.fullmatch(r"[EW]\d{4}", code), code
        assert c.summary and "\n" not in c.summary and not c.summary.endswith("."), code
        # warnings: the program linter's (ucc.lint), the network linter's (vm.netlint)
        # or ucc report's rows left out (W093x)
        assert (code[0] == "W") == (c.where.startswith(("ucc.lint.", "vm.netlint.")) or
                                    code.startswith("W093")), code


def test_every_code_emitted_is_registered():
    emitted = {}
    for mod, text in _sources().items():
        for code in LITERAL.findall(text):
            emitted.setdefault(code, []).append(mod)
    missing = {c: m for c, m in emitted.items() if c not in CODES}
    assert not missing, missing
    unused = set(CODES) - set(emitted)
    assert not unused, sorted(unused)


def test_every_code_is_emitted_where_the_registry_says():
    sources = _sources()
    for code, c in CODES.items():
        where = [m for m in sources if m == c.where or m.startswith(c.where + ".")]
        assert where, (code, c.where)
        assert any(f'"{code}"' in sources[m] for m in where), (code, c.where)


def test_every_code_has_an_entry_in_the_docs():
    doc = DOC.read_text(encoding="utf-8")
    missing = [code for code in CODES if explain_text(code, doc) is None]
    assert not missing, missing


def test_every_code_in_the_docs_is_registered():
    doc = DOC.read_text(encoding="utf-8")
    unknown = set(re.findall(r"\b([EW]\d{4})\b", doc)) - set(CODES)
    assert not unknown, sorted(unknown)


def test_checker_and_linter_read_the_registry():
    from ucc.check.codes import CODES as FRONT_END
    from ucc.lint import CHECKS, CODES as LINT
    assert set(FRONT_END) == set(emitted_by("ucc.check"))
    assert all(FRONT_END[c][0] == CODES[c].summary for c in FRONT_END)
    assert LINT == {c: v.summary for c, v in CODES.items() if v.where.startswith("ucc.lint.")}
    for mod in CHECKS:
        assert mod.CODES == emitted_by(mod.__name__), mod.__name__
    from vm.netlint import CHECKS as NET_CHECKS, CODES as NET
    assert NET == {c: v.summary for c, v in CODES.items() if v.where.startswith("vm.netlint.")}
    for mod in NET_CHECKS:
        assert mod.CODES == emitted_by(mod.__name__), mod.__name__


def test_vm_codes_are_explained():
    from click.testing import CliRunner

    from ucc.cli import main
    r = CliRunner().invoke(main, ["explain", "E1101"])
    assert r.exit_code == 0, r.output
    assert r.output == "E1101: not YAML (malformed, binary, not UTF-8, empty)\n"
    for code in ("E1301", "E1402", "E1502"):
        r = CliRunner().invoke(main, ["explain", code])
        assert r.exit_code == 0 and r.output.startswith(f"{code}: "), r.output


def test_the_registry_is_light():
    """Importable by every layer: it imports nothing of ucc or vm (nor numpy)."""
    code = ("import sys, ucc; before = set(sys.modules); import ucc.codes; "
            "print(sorted(set(sys.modules) - before), 'numpy' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                       text=True, check=True)
    assert r.stdout.strip() == "['ucc.codes'] False"

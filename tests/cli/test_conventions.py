"""The command line's conventions (docs/cli.md): ``-`` reads stdin and
``--stdin-filename`` names it; ``--format json`` is one versioned document on stdout
for every command; ``-f`` is the deprecated spelling of ``compile --emit``; file
arguments are ``click.Path`` (shells complete them), ``--chip`` completes the built-in
profiles and a network argument the built-in networks."""
from __future__ import annotations

import json

import click
import pytest
from click.testing import CliRunner

from tests.support.golden import ROOT, run_cli

GATE = (ROOT / "programs" / "gate.uc").read_text(encoding="utf-8")
RING = (ROOT / "programs" / "ring_relay.yaml").read_text(encoding="utf-8")


def _commands():
    """(name, command) of every command of ``ucc``, groups' subcommands included."""
    from ucc.cli import main
    ctx = click.Context(main)
    out = []
    for name in main.list_commands(ctx):
        cmd = main.get_command(ctx, name)
        if isinstance(cmd, click.Group):
            out += [(f"{name} {s}", cmd.get_command(ctx, s)) for s in cmd.list_commands(ctx)]
        else:
            out.append((name, cmd))
    return out


# ---------------------------------------------------------------- stdin
def test_compile_reads_stdin_named_by_stdin_filename():
    r = run_cli(["compile", "-", "--emit", "words"], input=GATE)
    assert r.exit_code == 0, r.output
    assert r.stdout == run_cli(["compile", "programs/gate.uc", "--emit", "words"]).stdout
    r = run_cli(["compile", "-", "--emit", "listing", "--stdin-filename", "cell.uc"],
                input=GATE)
    assert r.exit_code == 0 and "cell.uc:" in r.stdout
    r = run_cli(["compile", "-"], input=GATE)          # the object to stdout, not '-.ucx'
    assert r.exit_code == 0 and json.loads(r.stdout)["format"] == "ucx/1"
    assert not (ROOT / "-.ucx").exists()


def test_stdin_diagnostics_carry_the_stdin_filename():
    bad = "state x = 0\nx = y\n"
    r = run_cli(["compile", "-", "--stdin-filename", "src/cell.uc"], input=bad)
    assert r.exit_code == 1
    assert r.stderr.startswith("src/cell.uc:2:5: error[E0")
    assert "    2 | x = y" in r.stderr                 # the source line, from stdin
    r = run_cli(["compile", "-"], input=bad)
    assert r.stderr.startswith("<stdin>:2:5: error[E0")
    r = run_cli(["lint", "-", "--stdin-filename", "cell.uc", "--format", "json"], input=bad)
    (d,) = json.loads(r.stdout)["diagnostics"]
    assert d["span"]["file"] == "cell.uc" and d["span"]["line"] == 2


def test_includes_and_programs_resolve_from_the_stdin_filename_folder():
    r = run_cli(["compile", "-", "--stdin-filename", "ucc/stdlib/templates/x.uc"],
                input='include "../lcg.uc"\nstate s = 1\ns = lcg_next(s)\n')
    assert r.exit_code == 0, r.output
    # a network's programs: beside the name given (programs/), not the working folder
    r = run_cli(["run", "-", "--steps", "9", "--engine", "batched"], input=RING)
    assert r.exit_code == 1 and "gate.uc" in r.stderr
    r = run_cli(["run", "-", "--steps", "9", "--engine", "batched", "--stdin-filename",
                 "programs/ring.yaml"], input=RING)
    assert r.exit_code == 0, r.output
    assert r.stdout.startswith("ran programs/ring.yaml: 9 steps")
    r = run_cli(["map", "-", "--stdin-filename", "programs/ring.yaml"], input=RING)
    assert r.exit_code == 0 and "18 neurons in 2 populations" in r.stdout


def test_lint_reads_stdin_sources_networks_and_objects(tmp_path):
    r = run_cli(["lint", "-", "--stdin-filename", "programs/ring.yaml"], input=RING)
    assert r.exit_code == 0 and "lint: 1 file, 0 errors" in r.stderr, r.output
    obj = run_cli(["compile", "programs/gate.uc", "-o", "-"]).stdout
    r = run_cli(["lint", "-"], input=obj)
    assert r.exit_code == 0, r.output
    r = run_cli(["disasm", "-"], input=obj)
    assert r.exit_code == 0 and "neuron gate" in r.stdout
    r = run_cli(["disasm", "-", "--stdin-filename", "g.ucx"], input="not json")
    assert r.exit_code == 1 and "error[E0901]: g.ucx: not a ucc object file" in r.stderr


def test_a_file_of_the_wrong_kind_on_stdin():
    r = run_cli(["run", "-"], input=GATE)
    assert r.exit_code == 1 and "error[E0916]: <stdin> is a .uc source" in r.stderr
    r = run_cli(["compile", "-", "--stdin-filename", "n.yaml"], input=RING)
    assert r.exit_code == 1 and "E0916" in r.stderr


def test_policies_from_stdin(tmp_path):
    r = run_cli(["eval", "-", "--stdin-filename", "p.json"], input="{")
    assert r.exit_code == 1 and r.stderr.startswith("p.json:1:2: error[E0920]")
    r = run_cli(["render", "-", "-o", str(tmp_path / "x.gif")], input="[]")
    assert r.exit_code == 1 and "<stdin>" in r.stderr and "E0920" in r.stderr


def test_stdin_filename_needs_a_dash():
    r = run_cli(["compile", "programs/gate.uc", "--stdin-filename", "x.uc"])
    assert r.exit_code == 2 and "--stdin-filename names the file read from '-'" in r.stderr


def test_every_command_reading_a_file_takes_dash_and_a_path_type():
    """FILE arguments are click.Path with '-' allowed (names complete in a shell), and
    a command that takes one has --stdin-filename."""
    words = {"explain": "code", "new": "name", "list": "what", "report": "folder"}
    for name, cmd in _commands():
        args = [p for p in cmd.params if isinstance(p, click.Argument)]
        for a in args:
            if words.get(name) == a.name:
                continue
            assert isinstance(a.type, click.Path), (name, a.name)
            assert a.type.allow_dash, (name, a.name)
            assert "stdin_filename" in {p.name for p in cmd.params}, name


# ---------------------------------------------------------------- --format json
def _schema() -> dict:
    """The JSON Schema of docs/diagnostics.md ("JSON output")."""
    text = (ROOT / "docs" / "diagnostics.md").read_text(encoding="utf-8")
    block = text.split("<!-- schema -->", 1)[1].split("```json", 1)[1].split("```", 1)[0]
    return json.loads(block)


def check_document(doc: dict) -> None:
    """``doc`` has the schema's fields, with the values it allows (a hand check of the
    schema's few rules: no JSON Schema library is needed)."""
    import re
    schema = _schema()
    assert set(doc) == set(schema["required"])
    assert doc["version"] == schema["properties"]["version"]["const"]
    item = schema["properties"]["diagnostics"]["items"]
    span = item["properties"]["span"]["oneOf"][1]
    for d in doc["diagnostics"]:
        assert set(d) == set(item["required"])
        assert d["severity"] in item["properties"]["severity"]["enum"]
        assert re.match(item["properties"]["code"]["pattern"], d["code"])
        assert isinstance(d["message"], str) and all(isinstance(n, str) for n in d["notes"])
        assert d["span"] is None or (set(d["span"]) == set(span["required"]) and
                                     d["span"]["line"] >= 1 and d["span"]["col"] >= 1)


def test_every_command_has_format_json():
    for name, cmd in _commands():
        if name == "lsp":                  # speaks LSP on stdout: diagnostics go to the client
            continue
        opt = next((p for p in cmd.params if p.name == "diag_format"), None)
        assert opt is not None and opt.opts == ["--format"], name
        assert list(opt.type.choices) == ["text", "json"], name


@pytest.mark.parametrize("argv", [
    ["compile", "tests/cli/inputs/err_syntax.uc"],
    ["run", "programs/gate.uc"],
    ["map", "nope.yaml"],
    ["explain", "E0000"],
    ["list", "--path", "nope"],
    ["experiment", "--agents", "0", "--out", "/nonexistent/x"],
])
def test_json_diagnostics_are_one_versioned_document_on_stdout(argv):
    r = run_cli([*argv, "--format", "json"])
    assert r.exit_code == 1, r.output
    assert r.stderr == ""
    doc = json.loads(r.stdout)
    check_document(doc)
    assert doc["diagnostics"] and all(d["severity"] == "error" for d in doc["diagnostics"])


def test_lint_always_writes_the_document():
    r = run_cli(["lint", "programs/gate.uc", "--format", "json"])
    assert r.exit_code == 0 and json.loads(r.stdout) == {"version": 1, "diagnostics": []}
    r = run_cli(["lint", "tests/cli/inputs/warn_lint.uc", "--format", "json"])
    check_document(json.loads(r.stdout))


def test_the_schema_is_the_code_s():
    from ucc.diag import JSON_VERSION
    schema = _schema()
    assert schema["properties"]["version"]["const"] == JSON_VERSION
    item = schema["properties"]["diagnostics"]["items"]
    assert set(item["required"]) == {"severity", "code", "message", "span", "notes"}


# ---------------------------------------------------------------- compile -f / --emit
def test_dash_f_is_deprecated_for_emit():
    new = run_cli(["compile", "programs/gate.uc", "--emit", "words"])
    old = run_cli(["compile", "programs/gate.uc", "-f", "words"])
    assert old.exit_code == 0 and old.stdout == new.stdout
    assert "note: -f is deprecated" in old.stderr and "use --emit words" in old.stderr
    assert new.stderr == ""
    r = run_cli(["compile", "programs/gate.uc", "-f", "words", "--emit", "listing"])
    assert r.exit_code == 2 and "disagree" in r.stderr


# ---------------------------------------------------------------- shell completion
def _complete(words: str, monkeypatch) -> list[tuple[str, str]]:
    from ucc.cli import main
    parts = words.split(" ")
    r = CliRunner().invoke(main, [], prog_name="ucc", env={
        "_UCC_COMPLETE": "bash_complete", "COMP_WORDS": words,
        "COMP_CWORD": str(len(parts) - 1)})
    return [tuple(line.split(",", 1)) for line in r.stdout.splitlines()]


def test_completion(monkeypatch):
    monkeypatch.chdir(ROOT)
    assert _complete("ucc run --chip lo", monkeypatch) == [("plain", "loihi2"),
                                                           ("file", "lo")]
    got = _complete("ucc run qlearn-i", monkeypatch)
    assert ("plain", "qlearn-infer") in got and ("file", "qlearn-i") in got
    assert _complete("ucc compile prog", monkeypatch) == [("file", "prog")]
    assert _complete("ucc new x --from li", monkeypatch) == [("plain", "lif")]
    assert ("plain", "list") in _complete("ucc li", monkeypatch)


def test_bash_source_is_the_documented_script():
    from ucc.cli import main
    r = CliRunner().invoke(main, [], prog_name="ucc", env={"_UCC_COMPLETE": "bash_source"})
    assert "_ucc_completion()" in r.stdout and "complete -o nosort -F _ucc_completion ucc" \
        in r.stdout
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "_UCC_COMPLETE=bash_source ucc" in readme


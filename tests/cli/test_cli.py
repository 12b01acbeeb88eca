"""CLI behaviour: exit codes, diagnostics for bad files and options, no tracebacks."""
import json

import pytest

from tests.support.golden import ROOT, run_cli
from ucc.backend.assemble import assemble
from ucc.backend.objfile import save
from ucc.ir import LoweredProgram, MInstr, Port, Register
from ucc.profile import default_profile


@pytest.fixture
def obj_file(tmp_path):
    p = default_profile()
    prog = LoweredProgram("tiny", "tiny.uc", [Register("v", 0, "state", -5, 5, 1)],
                          [Port("a", 0, "in", *p.payload_range)],
                          [Port("o", 0, "out", *p.payload_range)],
                          [MInstr("rdin", [1, 0]), MInstr("bz", [1, 3]),
                           MInstr("send", [0, 0]), MInstr("end", [])])
    path = tmp_path / "tiny.ucx"
    save(assemble(prog, p), path)
    return path


def test_disasm_of_object(obj_file):
    r = run_cli(["disasm", str(obj_file)])
    assert r.exit_code == 0, r.output
    assert "state v: -5..5 = 1" in r.stdout
    assert "bz     r1, L3" in r.stdout and "L3:" in r.stdout


def test_disasm_to_unwritable_path(obj_file, tmp_path):
    r = run_cli(["disasm", str(obj_file), "-o", str(tmp_path / "no" / "such" / "x.uc")])
    assert r.exit_code == 1
    assert "error[E0911]" in r.stderr and "Traceback" not in r.output


def test_disasm_to_directory(obj_file, tmp_path):
    r = run_cli(["disasm", str(obj_file), "-o", str(tmp_path)])
    assert r.exit_code == 1 and "E0911" in r.stderr


@pytest.mark.parametrize("content, code", [
    ("not json", "E0901"), ('{"format": "elf"}', "E0901"), ("[1, 2]", "E0901"),
    ('{"format": "ucx/1", "words": ["0xffffffff"], "name": "x", "profile": "loihi2", '
     '"registers": [], "inputs": [], "outputs": []}', "E0902"),
])
def test_bad_objects(tmp_path, content, code):
    f = tmp_path / "bad.ucx"
    f.write_text(content)
    r = run_cli(["disasm", str(f)])
    assert r.exit_code == 1 and f"error[{code}]" in r.stderr, r.output


def test_missing_and_directory_inputs(tmp_path):
    for argv in (["disasm", str(tmp_path / "none.ucx")], ["disasm", str(tmp_path)],
                 ["compile", str(tmp_path / "none.uc")], ["compile", str(tmp_path)],
                 ["lint", str(tmp_path / "none.uc")]):
        r = run_cli(argv)
        assert r.exit_code == 1, (argv, r.output)
        assert "error[E09" in r.stderr or "error[E09" in r.stdout
        assert "Traceback" not in r.output


def test_non_utf8_source(tmp_path):
    f = tmp_path / "bin.uc"
    f.write_bytes(b"\xff\xfe\x00")
    r = run_cli(["compile", str(f)])
    assert r.exit_code == 1 and "E0910" in r.stderr and "UTF-8" in r.stderr


def test_bad_chip(obj_file, tmp_path):
    r = run_cli(["disasm", str(obj_file), "--chip", "nosuchchip"])
    assert r.exit_code == 1 and "error[E0912]" in r.stderr
    bad = tmp_path / "chip.toml"
    bad.write_text("[public\n")
    r = run_cli(["isa", "--chip", str(bad)])
    assert r.exit_code == 1 and "E0912" in r.stderr


def test_json_diagnostics(tmp_path):
    r = run_cli(["disasm", str(tmp_path / "none.ucx"), "--format", "json"])
    assert r.exit_code == 1
    doc = json.loads(r.stdout)                   # one document, on stdout
    assert doc["version"] == 1 and r.stderr == ""
    recs = doc["diagnostics"]
    assert recs[0]["code"] == "E0903" and recs[0]["severity"] == "error"


def test_bad_usage_exits_2():
    assert run_cli(["compile"]).exit_code == 2
    assert run_cli(["compile", "x.uc", "-f", "elf"]).exit_code == 2
    assert run_cli(["nosuchcommand"]).exit_code == 2


def test_lint_object_file(obj_file):
    r = run_cli(["lint", str(obj_file)])
    assert r.exit_code == 0
    r = run_cli(["lint", "--werror", str(obj_file)])
    assert r.exit_code == 0 and "0 warnings" in r.stderr


def test_isa_check_and_stdout():
    r = run_cli(["isa", "--check"])
    assert r.exit_code == 0, r.output
    r = run_cli(["isa"])
    assert r.exit_code == 0 and r.stdout.startswith("# ucc ISA reference")
    assert r.stdout == (ROOT / "docs" / "isa.md").read_text()


def test_new_refuses_bad_names_and_overwrites(tmp_path):
    assert run_cli(["new", "1abc", "-o", str(tmp_path / "a.uc")]).exit_code == 1
    assert "E0913" in run_cli(["new", "add", "-o", str(tmp_path / "a.uc")]).stderr
    f = tmp_path / "n.uc"
    f.write_text("keep")
    r = run_cli(["new", "n", "-o", str(f)])
    assert r.exit_code == 1 and "E0914" in r.stderr and f.read_text() == "keep"
    assert run_cli(["new", "n", "-o", str(f), "--force"]).exit_code == 0
    assert "neuron n" in f.read_text()


def test_lazy_commands_register(monkeypatch):
    import sys
    import types

    import click

    from ucc import cli

    mod = types.ModuleType("fake_ucc_ext")

    @click.command()
    def hello():
        """Say hello."""
        click.echo("hello")
    mod.hello = hello
    monkeypatch.setitem(sys.modules, "fake_ucc_ext", mod)
    monkeypatch.setitem(cli.COMMANDS, "hello", "fake_ucc_ext:hello")
    r = run_cli(["--help"])
    assert "hello" in r.stdout
    assert run_cli(["hello"]).stdout == "hello\n"


def test_every_command_is_a_click_command_of_its_name():
    import click

    from ucc.cli import COMMANDS, main
    ctx = click.Context(main)
    for name, spec in COMMANDS.items():
        assert spec.startswith("ucc.cli."), spec
        cmd = main.get_command(ctx, name)
        assert isinstance(cmd, click.Command) and cmd.name == name, spec


def test_the_group_imports_no_numpy_nor_vm():
    """Start-up: `ucc run` on one agent is dominated by it; the group and a compiler
    command load neither numpy nor the VM."""
    import subprocess
    import sys
    code = ("import sys, ucc.cli, ucc.cli.compile, ucc.cli.explain; "
            "print(sorted(m for m in sys.modules if m == 'numpy' or m == 'vm' "
            "or m.startswith('vm.')))")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                       text=True, check=True)
    assert r.stdout.strip() == "[]"


def test_new_program_compiles_and_lints_clean(tmp_path):
    pytest.importorskip("ucc.frontend")
    f = tmp_path / "fresh.uc"
    r = run_cli(["new", "fresh", "-o", str(f)])
    assert r.exit_code == 0, r.output
    r = run_cli(["lint", "--werror", str(f)])
    assert r.exit_code == 0 and "0 warnings" in r.stderr, r.output
    out = tmp_path / "fresh.ucx"
    r = run_cli(["compile", str(f), "-o", str(out)])
    assert r.exit_code == 0 and out.exists()
    r = run_cli(["compile", str(f)])          # default output: beside the source
    assert r.exit_code == 0 and out.exists()


def test_compile_emits_and_unwritable_output(tmp_path):
    pytest.importorskip("ucc.frontend")
    src = str(ROOT / "programs" / "gate.uc")
    r = run_cli(["compile", src, "-o", "-"])
    assert r.exit_code == 0 and json.loads(r.stdout)["format"] == "ucx/1"
    r = run_cli(["compile", src, "-o", str(tmp_path / "missing" / "g.ucx")])
    assert r.exit_code == 1 and "E0911" in r.stderr
    r = run_cli(["compile", src, "-f", "words", "-o", str(tmp_path / "g.txt")])
    assert r.exit_code == 0 and (tmp_path / "g.txt").read_text().count("\n") >= 5


def test_lint_json_and_exit_codes():
    pytest.importorskip("ucc.frontend")
    warn = "tests/cli/inputs/warn_lint.uc"
    r = run_cli(["lint", warn, "--format", "json"])
    assert r.exit_code == 0
    codes = [d["code"] for d in json.loads(r.stdout)["diagnostics"]]
    assert codes == ["W0101", "W0102", "W0401", "W0301", "W0402", "W0601"]
    assert run_cli(["lint", "--werror", warn]).exit_code == 1
    assert run_cli(["lint", "tests/cli/inputs/err_syntax.uc"]).exit_code == 1


def test_lint_allow_comment(tmp_path):
    pytest.importorskip("ucc.frontend")
    f = tmp_path / "a.uc"
    f.write_text("in x: -8..8\nout o\nsend(o, x >> 1)   // lint: allow W0301\nend\n")
    r = run_cli(["lint", "--werror", str(f)])
    assert r.exit_code == 0, r.output
    f.write_text("in x: -8..8\nout o\nsend(o, x >> 1)\nend\n")
    assert run_cli(["lint", "--werror", str(f)]).exit_code == 1


def test_new_into_a_folder(tmp_path):
    r = run_cli(["new", "cell", "-o", str(tmp_path)])
    assert r.exit_code == 0 and (tmp_path / "cell.uc").exists()


def test_explain():
    r = run_cli(["explain", "W0301"])
    assert r.exit_code == 0 and "shr_floor" in r.stdout
    r = run_cli(["explain", "e0501"])
    assert r.exit_code == 0 and "division" in r.stdout
    r = run_cli(["explain", "W0999"])
    assert r.exit_code == 1 and "E0915" in r.stderr


def test_explain_without_the_docs_gives_the_registry_line(monkeypatch, tmp_path):
    """A package whose docs cannot be read: the code's one-line summary, and why."""
    import ucc.builtin
    from ucc.codes import CODES
    monkeypatch.setattr(ucc.builtin, "doc_path", lambda name: tmp_path / name)
    r = run_cli(["explain", "E1401"])
    assert r.exit_code == 0 and r.stdout == f"E1401: {CODES['E1401'].summary}\n"
    assert "cannot read diagnostics.md" in r.stderr
    assert run_cli(["explain", "W0999"]).exit_code == 1


def test_every_registered_code_is_explained():
    from ucc.codes import CODES
    for code in CODES:
        r = run_cli(["explain", code])
        assert r.exit_code == 0, (code, r.output)
        assert r.stdout.startswith((f"{code}: ", f"### {code}")), (code, r.output)

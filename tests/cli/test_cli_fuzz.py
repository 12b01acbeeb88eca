"""No object file, however mangled, makes disasm or lint crash: they exit 0 or 1 with
diagnostics, never an internal error (E0999) or a traceback."""
import copy
import json

from hypothesis import HealthCheck, given, settings, strategies as st

from tests.support.golden import run_cli
from ucc.backend.assemble import assemble
from ucc.ir import LoweredProgram, MInstr, Port, Register
from ucc.profile import default_profile

P = default_profile()
BASE = assemble(LoweredProgram(
    "t", "t.uc", [Register("v", 0, "state", -5, 5, 1), Register("k", 1, "param", 0, 3, 2)],
    [Port("a", 0, "in", -9, 9)], [Port("o", 0, "out", *P.payload_range)],
    [MInstr("rdin", [2, 0]), MInstr("bz", [2, 3]), MInstr("send", [0, 0]),
     MInstr("end", [])]), P).to_dict()

json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-2**40, 2**40) | st.text(max_size=8),
    lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=5), c, max_size=4),
    max_leaves=10)


@st.composite
def mangled(draw):
    d = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from([
            ("words",), ("registers",), ("inputs",), ("outputs",), ("symbols",),
            ("source_map",), ("flags",), ("lines",), ("profile",), ("name",),
            ("registers", 0, "index"), ("registers", 0, "lo"), ("registers", 1, "kind"),
            ("inputs", 0, "index"), ("words", 1), ("source_map", 0), ("symbols", "x"),
            ("registers", 0, "name")]))
        value = draw(json_values | st.sampled_from(
            ["0xffffffff", "0x7c000000", -1, 99, "add", "", "a b"]))
        try:
            target = d
            for key in path[:-1]:
                target = target[key]
            target[path[-1]] = value
        except (TypeError, KeyError, IndexError):
            pass   # an earlier mutation replaced the container
    return d


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(mangled())
def test_mangled_objects_are_diagnosed(tmp_path, d):
    f = tmp_path / "m.ucx"
    f.write_text(json.dumps(d))
    for cmd in ("disasm", "lint"):
        r = run_cli([cmd, str(f)])
        assert r.exit_code in (0, 1), r.output
        assert "E0999" not in r.output, r.output
        assert r.exception is None or isinstance(r.exception, SystemExit)


def test_a_port_or_register_index_outside_the_profile_is_diagnosed(tmp_path):
    # found by the fuzz test above: disasm declared every port up to the highest index,
    # and an index of 2^31 hung it.  The first index past the profile's is refused.
    for key, k, top in (("inputs", 0, P.input_ports), ("outputs", 0, P.output_ports),
                        ("registers", 1, P.registers)):
        d = copy.deepcopy(BASE)
        d[key][k]["index"] = top
        f = tmp_path / "m.ucx"
        f.write_text(json.dumps(d))
        for cmd in ("disasm", "lint"):
            r = run_cli([cmd, str(f)])
            assert r.exit_code == 1 and "E0904" in r.output, r.output
    f = tmp_path / "ok.ucx"
    f.write_text(json.dumps(BASE))
    assert run_cli(["disasm", str(f)]).exit_code == 0


def _ucc(*args, cwd=None):
    # a subprocess with a timeout: a regression here hangs, and must fail instead
    import subprocess
    import sys
    return subprocess.run([sys.executable, "-m", "ucc.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def test_paths_named_inside_an_object_are_not_opened_blindly(tmp_path):
    # found in review: lint read the object's 'source' path to show a line (a FIFO hung
    # it, /dev/zero ate memory) and disasm loaded the object's 'profile' field as a path
    import os
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    d = copy.deepcopy(BASE)
    d["source"] = str(fifo)
    d["source_map"] = [[str(fifo), 1, 1]] * len(d["words"])
    f = tmp_path / "src.ucx"
    f.write_text(json.dumps(d))
    r = _ucc("lint", str(f))
    assert r.returncode in (0, 1) and "E0999" not in r.stderr + r.stdout, r.stderr
    d = copy.deepcopy(BASE)
    d["profile"] = str(fifo)
    f.write_text(json.dumps(d))
    r = _ucc("disasm", str(f))
    assert r.returncode == 1 and "E0912" in r.stderr and "not built in" in r.stderr, r.stderr
    assert _ucc("disasm", str(f), "--chip", "loihi2").returncode == 0
    r = _ucc("disasm", str(f), "--chip", str(fifo))
    assert r.returncode == 1 and "not a regular file" in r.stderr, r.stderr


def test_the_vm_refuses_an_object_with_an_index_outside_the_profile(tmp_path, engine):
    # 'ucc run' indexed the register file by the object's index (E0999 IndexError)
    d = copy.deepcopy(BASE)
    d["registers"][1]["index"] = 99
    (tmp_path / "p.ucx").write_text(json.dumps(d))
    (tmp_path / "n.yaml").write_text("steps: 2\npopulations:\n  A:\n    program: p.ucx\n"
                                     "    size: 2\nconnections: []\n")
    r = _ucc("run", "n.yaml", "--agents", "2", "--engine", engine, cwd=tmp_path)
    assert r.returncode == 1 and "E0904" in r.stderr and "p.ucx" in r.stderr, r.stderr

"""ucc experiment and ucc report against hostile folders: two writers, a changed
network, damaged rows, huge parameters, special files (issue 19)."""
from __future__ import annotations

import json
import os
import pickle
import shutil
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from ucc.cli import main
from ucc.diag import DiagnosticError, error
from ucc.experiment import runner
from ucc.experiment.runner import COLUMNS, read_rows

ROOT = Path(__file__).resolve().parents[2]
TINY = ["--agents", "2", "--budgets", "200,400", "--trials", "3", "--workers", "1",
        "--no-progress"]


def invoke(*args):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


def test_a_second_writer_is_refused_naming_the_first(tmp_path):
    out = tmp_path / "exp"
    out.mkdir()
    lock = runner.FolderLock(out)
    try:
        r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu")
        assert r.exit_code == 1 and "E0930" in r.output
        assert f"pid {os.getpid()}" in r.output and "being written" in r.output
        assert not (out / "agents.csv").exists()
    finally:
        lock.release()
    # a lock file left by a killed run (no process holds it) is taken over
    (out / ".lock").write_text(json.dumps({"pid": 999999, "host": "gone", "started": 0}))
    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu")
    assert r.exit_code == 0, r.output
    assert len(read_rows(out / "agents.csv")) == 2 * 2 + 2


def _copy_circuit(tmp_path: Path) -> Path:
    dst = tmp_path / "circuit"
    shutil.copytree(ROOT / "programs", dst, ignore=shutil.ignore_patterns("*.ucx", "demo",
                                                                         "examples"))
    return dst / "qlearn.yaml"


def test_a_resume_with_a_changed_network_is_refused(tmp_path):
    net = _copy_circuit(tmp_path)
    out = tmp_path / "exp"
    args = ["experiment", "--out", str(out), *TINY, "--platform", "vm", "--network", str(net)]
    assert invoke(*args).exit_code == 0
    meta = json.loads((out / "experiment.json").read_text())
    assert set(meta["network_hash"]["programs"]) >= {"Rc", "Cp", "Op"}
    assert "nothing to do" in invoke(*args).output              # unchanged: resumes
    rate = net.parent / "rate.uc"
    rate.write_text(rate.read_text().replace("const L0 = 5", "const L0 = 6"))
    r = invoke(*args)
    assert r.exit_code == 1 and "population Rc's program rate.uc has changed" in r.output
    net.write_text(net.read_text().replace("steps: 450000", "steps: 450001"))
    rate.write_text(rate.read_text().replace("const L0 = 6", "const L0 = 5"))
    r = invoke(*args)
    assert r.exit_code == 1 and "the network file has changed" in r.output


def test_a_bad_network_is_a_diagnostic_before_any_folder(tmp_path):
    net = _copy_circuit(tmp_path)
    (net.parent / "gate.uc").write_text("neuron gate\nin gate\nstate x = 0\nx = y\n")
    out = tmp_path / "exp"
    r = invoke("experiment", "--out", str(out), *TINY[:-3], "--workers", "2",
               "--platform", "vm", "--network", str(net))
    assert r.exit_code == 1 and "gate.uc:4" in r.output and "E0999" not in r.output
    assert not out.exists()


def test_diagnostics_survive_pickling():
    e = error("E1116", "a message", None, "a note")
    back = pickle.loads(pickle.dumps(e))
    assert isinstance(back, DiagnosticError)
    assert back.diagnostics == e.diagnostics


GOOD = "cpu,200,0,200,False,9.5,False,8,11,0.01,1000000,policies/cpu/200/seed-0.json"


@pytest.mark.parametrize("line, reason", [
    ("vm,2000,garbage", "fields"),
    (GOOD.replace("9.5", "nan"), "outside"),
    (GOOD.replace("9.5", "1e309"), "outside"),
    (GOOD.replace("cpu,200,0", "cpu,-5,0"), "outside"),
    (GOOD.replace(",0,200,", ",0," + "9" * 5000 + ","), "digits"),
    (GOOD.replace("False,9.5,False", "maybe,9.5,False"), "True or False"),
    (GOOD.replace("cpu,", "gpu,", 1), "unknown platform"),
    (GOOD, "again"),
])
def test_damaged_rows_are_refused_or_dropped_by_name(tmp_path, line, reason):
    out = tmp_path / "exp"
    out.mkdir()
    (out / "agents.csv").write_text(",".join(COLUMNS) + "\n" + GOOD + "\n" + line + "\n"
                                    + GOOD.replace(",0,200,", ",1,200,") + "\n")
    r = invoke("report", str(out), "--no-figures")
    assert r.exit_code == 1 and "agents.csv:3:" in r.output and reason in r.output, r.output
    assert "--drop-bad-rows" in r.output
    r = invoke("report", str(out), "--no-figures", "--drop-bad-rows")
    assert r.exit_code == 0, r.output
    assert "agents.csv:3:1: warning[W0931]" in r.output
    assert "| 200 | 2 |" in r.output                       # the two good agents, once each


def test_a_record_that_is_not_an_object_and_special_files(tmp_path):
    out = tmp_path / "exp"
    out.mkdir()
    (out / "experiment.json").write_text("[1, 2]")
    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu")
    assert r.exit_code == 1 and "not an experiment record" in r.output
    fifo = tmp_path / "fifo"
    fifo.mkdir()
    os.mkfifo(fifo / "agents.csv")
    t0 = time.monotonic()
    r = invoke("report", str(fifo), "--no-figures")
    assert r.exit_code == 1 and "not a regular file" in r.output
    assert time.monotonic() - t0 < 5


@pytest.mark.parametrize("args, message", [
    (["--budgets", "1:1000000000000:1"], "at most 1,000"),
    (["--budgets", "2000000000"], "at most 1,000,000,000"),
    (["--workers", "3000"], "per core"),
    (["--agents", "1000000000"], "at most 1,000,000"),
])
def test_huge_parameters_are_refused_at_once(tmp_path, args, message):
    t0 = time.monotonic()
    r = invoke("experiment", "--out", str(tmp_path / "exp"), "--platform", "cpu", *args)
    assert r.exit_code == 1 and message in r.output, r.output
    assert time.monotonic() - t0 < 2 and not (tmp_path / "exp").exists()


def test_a_changed_npy_table_is_a_changed_network(tmp_path):
    import numpy as np
    relay = ROOT / "programs" / "relay.uc"
    net = tmp_path / "net.yaml"
    net.write_text(f"populations:\n  A: {{program: {relay}, size: 3}}\n"
                   f"  B: {{program: {relay}, size: 3}}\nconnections:\n"
                   "  - {from: A.held_out, to: B.value, type: dense, weight: w.npy, "
                   "name: layer}\n")
    np.save(tmp_path / "w.npy", np.eye(3, dtype=np.int8))
    before = runner.network_fingerprint(str(net))
    np.save(tmp_path / "w.npy", 2 * np.eye(3, dtype=np.int8))
    after = runner.network_fingerprint(str(net))
    assert before["file"] == after["file"]
    assert runner.fingerprint_change(before, after) == "connection layer's synapses have changed"
    old = {k: v for k, v in before.items() if k != "connections"}   # an older record
    assert runner.fingerprint_change(old, before) is None


@pytest.mark.parametrize("damaged", [{"connections": 5}, [1, 2], {"programs": {"A": 3}}, 7])
def test_a_hand_edited_network_hash_is_unreadable_not_an_internal_error(tmp_path, damaged):
    net = _copy_circuit(tmp_path)
    out = tmp_path / "exp"
    args = ["experiment", "--out", str(out), *TINY, "--platform", "vm", "--network", str(net)]
    assert invoke(*args).exit_code == 0
    meta = json.loads((out / "experiment.json").read_text())
    meta["network_hash"] = damaged
    (out / "experiment.json").write_text(json.dumps(meta))
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 1 and "network_hash is unreadable" in r.output, r.output
    assert "E0999" not in r.output

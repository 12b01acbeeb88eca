"""The smallest inputs of the mutation fuzz's findings (test_mutations.py) and of
probing what it seldom reaches (a network's policy section), each an internal error
(E0999), a hang or an unbounded read before its fix: now a diagnostic with its code, or
a success where the file is optional.

A case is (the file's name in the folder, its text, the command, the exit status, the
code of its diagnostic and a part of the message); ``{f}`` is the file and ``{d}`` the
folder in the command.  A text of None makes the file a FIFO."""
from __future__ import annotations

import json
import os
import re
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from tests.support.limits import deadline
from tests.support.policies import falling_policy
from ucc.cli import main

ROOT = Path(__file__).resolve().parents[2]
PROFILE = (ROOT / "ucc" / "profiles" / "loihi2.toml").read_text()
POLICY = json.dumps(falling_policy(0.5))
RELAY = "populations:\n  A: {program: relay.uc, size: 2}\n"
INFER = (ROOT / "programs" / "qlearn-infer.yaml").read_text()
SAVE = ["run", "{f}", "--steps", "3", "--engine", "batched", "--save-policy", "{d}/p.json"]
AGENTS = (ROOT / "tests" / "experiment" / "data" / "agents.csv").read_text()
HEADER, ROW = AGENTS.split("\n")[:2]
ROW_CR = ROW.replace(",", ",\r", 1)                 # a carriage return inside a row
OBJECT = CliRunner().invoke(main, ["compile", str(ROOT / "programs" / "relay.uc"),
                                    "-o", "-"]).stdout
REPORT = ["report", "{d}", "--no-figures"]
EXPERIMENT = ["experiment", "--out", "{d}", "--platform", "cpu", "--agents", "1",
              "--budgets", "100", "--trials", "1", "--workers", "1", "--no-progress"]

CASES = {
    "a network nested 1000 deep": (
        "net.yaml", RELAY + "description: " + "[" * 1000 + "]" * 1000 + "\n",
        ["run", "{f}", "--steps", "1"], 1, "E1101", "nested more than 100 deep"),
    "a network mapping nested 1000 deep": (
        "net.yaml", RELAY + "description: " + "{a: " * 1000 + "1" + "}" * 1000 + "\n",
        ["map", "{f}"], 1, "E1101", "net.yaml:3:"),
    "a 5000-digit integer in a network": (
        "net.yaml", "populations:\n  A: {program: relay.uc, size: " + "9" * 5000 + "}\n",
        ["run", "{f}", "--steps", "1"], 1, "E1102", "net.yaml:2:"),
    "a date that is none in a network": (
        "net.yaml", RELAY + "steps: 2024-13-01\n", ["run", "{f}"], 1, "E1102",
        "month must be in 1..12"),
    "a 5000-digit integer in a chip profile": (
        "chip.toml", PROFILE.replace("state_bits = 24", "state_bits = " + "9" * 5000),
        ["compile", "{d}/relay.uc", "--chip", "{f}", "-o", "-"], 1, "E0912",
        "4300 digits"),
    "a chip profile nested 100,000 deep": (
        "chip.toml", PROFILE + "x = " + "[" * 100_000 + "]" * 100_000 + "\n",
        ["compile", "{d}/relay.uc", "--chip", "{f}", "-o", "-"], 1, "E0912",
        "nested too deeply"),
    "a chip profile larger than a MiB": (
        "chip.toml", PROFILE + "#" * (1 << 20) + "\n",
        ["compile", "{d}/relay.uc", "--chip", "{f}", "-o", "-"], 1, "E0912",
        "larger than 1,048,576 bytes"),
    "a chip profile whose fields do not fit its word": (
        "chip.toml", PROFILE.replace("opcode_bits = 6", "opcode_bits = 10"),
        ["compile", "{d}/relay.uc", "--chip", "{f}", "-o", "-"], 1, "E0912",
        "key 'word_bits': 32 bits cannot hold the fields of 'addi': opcode 10 + rd 4"),
    "a chip profile whose opcodes do not fit": (
        "chip.toml", PROFILE.replace("opcode_bits = 6", "opcode_bits = 4"),
        ["disasm", "{d}/relay.ucx", "--chip", "{f}"], 1, "E0912",
        "key 'opcode_bits': 4 bits cannot hold opcode 0x3f"),
    "a bare CR in a row of agents.csv": (
        "agents.csv", f"{HEADER}\n{ROW}\n{ROW_CR}\n", REPORT, 1,
        "E0930", "agents.csv:3: not a row of an agent: not CSV"),
    "a bare CR in a row of agents.csv, dropped": (
        "agents.csv", f"{HEADER}\n{ROW}\n{ROW_CR}\n",
        REPORT + ["--drop-bad-rows"], 0, "W0931", "agents.csv:3:1"),
    "a field of 200,000 characters in agents.csv": (
        "agents.csv", f"{HEADER}\n{ROW}\n{ROW}{'x' * 200_000}\n", REPORT, 1, "E0930",
        "field larger than field limit"),
    "a header of agents.csv that is not CSV": (
        "agents.csv", f"{HEADER}\r{HEADER}\n{ROW}\n", REPORT, 1, "E0930",
        "not an agents.csv of this version"),
    "an experiment.json nested 1000 deep, for ucc report": (
        "experiment.json", "[" * 1000 + "]" * 1000, REPORT, 0, None, "| Success rate |"),
    "an experiment.json that is a FIFO, for ucc report": (
        "experiment.json", None, REPORT, 0, None, "| Success rate |"),
    "an experiment.json with a 5000-digit number, for ucc experiment": (
        "experiment.json", '{"agents": ' + "9" * 5000 + "}", EXPERIMENT, 1, "E0930",
        "unreadable (Exceeds the limit (4300 digits)"),
    "an object whose source map has a line 1e309": (
        "relay.ucx", re.sub(r'("[^"]*relay\.uc",\s*)\d+', r"\g<1>1e309", OBJECT, count=1),
        ["disasm", "{f}"], 1, "E0901", "source_map line: expected an integer, got inf"),
    "an object without a name": (
        "relay.ucx", OBJECT.replace('"name": "relay",', "", 1), ["disasm", "{f}"], 1,
        "E0901", "malformed ucc object: missing key 'name'"),
    "a policy whose edge is a 400-digit integer": (
        "p.json", POLICY.replace("[-2.0,", "[" + "9" * 400 + ",", 1),
        ["eval", "{f}", "--trials", "1"], 1, "E0920",
        "edges[1] (theta_dot)[0]: expected a finite number of at most 64 bits"),
    "a policy section whose inputs are a list": (
        "net.yaml", INFER.replace("  inputs: Ip", "  inputs: [Ip]"), SAVE, 1, "E1103",
        "policy.inputs: expected a population name, got a list"),
    "a policy section whose score population counts no episodes": (
        "net.yaml", re.sub(r"  score: Ep .*", "  score: Ip", INFER), SAVE[:-2], 1, "E1140",
        "policy.score: population 'Ip' has no register 'episodes'"),
    "a policy section whose scale is a word": (
        "net.yaml", INFER.replace("  scale: 4096", "  scale: abc"), SAVE, 1, "E1103",
        "policy.scale: expected a positive number"),
    "a policy section with one edge": (
        "net.yaml", INFER.replace("  edges: [th_lo, om_lo]", "  edges: [th_lo]"), SAVE, 1,
        "E1115", "1 parameter names, a policy has 2 features"),
    "a policy section whose discretization is a list": (
        "net.yaml", INFER.replace("  discretization: paper", "  discretization: [1]"), SAVE,
        1, "E1103", "policy.discretization: expected a discretization name"),
}


@pytest.mark.parametrize("name", CASES)
def test_a_finding_ends_in_its_diagnostic(tmp_path, name):
    file_name, text, argv, status, code, part = CASES[name]
    for program in (ROOT / "programs").glob("*.uc"):
        shutil.copy(program, tmp_path)
    (tmp_path / "agents.csv").write_text(AGENTS)
    (tmp_path / "relay.ucx").write_text(OBJECT)
    f = tmp_path / file_name
    if text is None:
        os.mkfifo(f)
    else:
        f.write_text(text)
    old = os.getcwd()
    os.chdir(tmp_path)
    try:
        with deadline(10):                              # a FIFO must not block
            r = CliRunner().invoke(main, [a.format(f=f, d=tmp_path) for a in argv])
    finally:
        os.chdir(old)
    assert r.exit_code == status, r.output
    assert "E0999" not in r.output and (code is None or f"[{code}]" in r.output), r.output
    assert part in r.output, r.output


def test_the_network_lint_reads_the_connection_list_once(tmp_path, monkeypatch):
    # found by the fuzz: a line of connections repeated 5,000 times made `ucc lint` take
    # 18 s (each warning's position listed every connection again); counted here, not
    # timed, so that a fast machine cannot hide the quadratic walk
    from vm.yamlnode import Y
    shutil.copy(ROOT / "programs" / "gate.uc", tmp_path)
    shutil.copy(ROOT / "programs" / "relay.uc", tmp_path)
    line = "  - {from: G.fire, to: R.emit, type: one_to_one, weight: 1}\n"
    ring = (ROOT / "programs" / "ring_relay.yaml").read_text()
    (tmp_path / "net.yaml").write_text(ring.replace(line, line * 300))
    listed = []
    items = Y.items
    monkeypatch.setattr(Y, "items", lambda self: listed.append(self.path) or items(self))
    r = CliRunner().invoke(main, ["lint", str(tmp_path / "net.yaml")])
    assert r.exit_code == 0 and "W1602" in r.output, r.output
    assert 0 < listed.count("connections") <= 3, listed.count("connections")

"""Every file kind ucc reads, mutated at random (tests/support/mutate.py: bytes, tokens
and lines, the parsed tree), ends in success or in a diagnostic with a code: never E0999,
never a traceback, never a hang or a memory bomb; and no list of names in any message
repeats a name (tests/support/messages.py).

Mutant ``i`` of a kind comes from ``random.Random(f"{kind}-{i}")`` and the kind's seed
file ``i % len(seeds)``, so a failure names its mutant (the test id) and reproduces.
The suite runs the number of mutants :data:`KINDS` gives each kind, in-process (click's
CliRunner), each command under a deadline and an address-space cap (tests/support/
limits.py); ``UCC_FUZZ_ROUNDS=R`` runs R times as many (mutants 0 .. R x N - 1).  A few bombs run as subprocesses under
``RLIMIT_AS`` and a timeout (:func:`test_bombs_are_refused_in_a_capped_process`).
"""
from __future__ import annotations

import os
import random
import re
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from tests.support.limits import Expired, deadline, memory_cap
from tests.support.messages import repeated_names
from tests.support.mutate import mutant
from tests.support.policies import falling_policy
from ucc.cli import main

ROOT = Path(__file__).resolve().parents[2]
PROGRAMS = ROOT / "programs"
ROUNDS = int(os.environ.get("UCC_FUZZ_ROUNDS", "1"))
SECONDS = 10                        # per command in-process
MEMORY = 2 << 30                    # bytes of address space a command may add

# kind -> (format, mutants per round, the mutant's file in the workspace, commands);
# in a command {f} is the mutant, {ws} the workspace, {engine} batched or reference,
# {infer} the inference network of a policy's discretization
KINDS = {
    "source": ("uc", 50, "net/mutant.uc", [
        ["compile", "{f}", "-o", "{ws}/out.ucx"],
        ["lint", "{f}"]]),
    "object": ("json", 60, "net/mutant.ucx", [
        ["disasm", "{f}"],
        ["lint", "{f}"],
        ["run", "{ws}/net/object.yaml", "--steps", "3", "--engine", "{engine}"]]),
    "network": ("yaml", 45, "net/mutant.yaml", [
        ["run", "{f}", "--steps", "3", "--engine", "{engine}"],
        ["run", "{f}", "--steps", "3", "--engine", "{engine}", "--save-policy",
         "{ws}/saved.json"],
        ["map", "{f}"],
        ["lint", "{f}"]]),
    "policy": ("json", 40, "policy.json", [
        ["eval", "{f}", "--trials", "1"],
        ["run", "{ws}/net/{infer}", "--policy", "{f}", "--steps", "9",
         "--engine", "{engine}"]]),
    "chip": ("toml", 40, "chip.toml", [
        ["compile", str(PROGRAMS / "gate.uc"), "--chip", "{f}", "-o", "{ws}/out.ucx"],
        ["disasm", "{ws}/gate.ucx", "--chip", "{f}"],
        ["run", "{ws}/net/ring_relay.yaml", "--chip", "{f}", "--steps", "3",
         "--engine", "{engine}"]]),
    "agents.csv": ("csv", 30, "exp/agents.csv", [
        ["report", "{ws}/exp", "--no-figures"],
        ["report", "{ws}/exp", "--no-figures", "--drop-bad-rows"]]),
    "experiment.json": ("json", 30, "exp/experiment.json", [
        ["report", "{ws}/exp", "--no-figures"],
        ["experiment", "--out", "{ws}/exp", "--platform", "cpu", "--agents", "1",
         "--budgets", "100", "--trials", "1", "--workers", "1", "--no-progress"]]),
}
ENGINES = ("batched", "reference")          # no C compiler call in the in-process fuzz
OBJECT_NET = "steps: 3\npopulations:\n  A: {program: mutant.ucx, size: 2}\n"


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Path:
    """A folder with the shipped programs and networks (net/), the seeds that are made
    by ucc itself (objects, policies trained by the paper's and the tuned network) and
    an experiment folder (exp/)."""
    ws = tmp_path_factory.mktemp("mutations")
    (ws / "net").mkdir()
    for p in [*PROGRAMS.glob("*.uc"), *PROGRAMS.glob("*.yaml")]:
        shutil.copy(p, ws / "net")
    (ws / "net" / "object.yaml").write_text(OBJECT_NET)
    (ws / "exp").mkdir()
    for name in ("gate", "cartpole"):
        run_ok(["compile", str(PROGRAMS / f"{name}.uc"), "-o", str(ws / f"{name}.ucx")])
    for net in ("qlearn", "qlearn-tuned"):
        run_ok(["run", str(ws / "net" / f"{net}.yaml"), "--updates", "50", "--engine",
                "batched", "--save-policy", str(ws / f"{net}.json")])
    return ws


def run_ok(argv: list[str]) -> None:
    r = CliRunner().invoke(main, argv)
    assert r.exit_code == 0, r.output


# the inference network that plays a policy seed
INFER = {"qlearn.json": "qlearn-infer.yaml", "qlearn-tuned.json": "qlearn-tuned-infer.yaml",
         "falling_policy(0.5)": "qlearn-tuned-infer.yaml"}


def seeds(kind: str, ws: Path) -> list[tuple[str, str]]:
    """(name, text) of each valid file the kind's mutants start from."""
    if kind == "source":
        files = sorted(PROGRAMS.glob("*.uc"))
    elif kind == "object":
        files = [ws / "gate.ucx", ws / "cartpole.ucx"]
    elif kind == "network":
        files = sorted(PROGRAMS.glob("*.yaml"))
    elif kind == "policy":
        import json
        return [("qlearn.json", (ws / "qlearn.json").read_text()),
                ("qlearn-tuned.json", (ws / "qlearn-tuned.json").read_text()),
                ("falling_policy(0.5)", json.dumps(falling_policy(0.5), indent=1))]
    elif kind == "chip":
        files = [ROOT / "ucc" / "profiles" / "loihi2.toml"]
    elif kind == "agents.csv":
        files = [ROOT / "tests" / "experiment" / "data" / "agents.csv",
                 ROOT / "docs" / "figures" / "paper" / "agents.csv"]
    else:
        files = [ROOT / "docs" / "figures" / "paper" / "experiment.json"]
    return [(f.name, f.read_text(encoding="utf-8")) for f in files]


# ------------------------------------------------------------------ the check
def problems(r) -> list[str]:
    """What is wrong with one command's result: exit status 0, or 1 with a coded
    diagnostic; no internal error, no traceback; no list that repeats a name."""
    out = r.output
    found = []
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        found.append(f"raised {type(r.exception).__name__}: {r.exception}")
    if r.exit_code not in (0, 1):
        found.append(f"exit status {r.exit_code}")
    if "E0999" in out or "Traceback" in out:
        found.append("an internal error")
    if "E0919" in out:               # ran out of memory: the input was not refused early
        found.append("out of memory (E0919) instead of a refusal")
    if r.exit_code == 1 and not re.search(r"error\[E\d{4}\]", out):
        found.append("exit status 1 without a coded error")
    found += [f"a list repeats a name: {line.strip()}" for line, _ in repeated_names(out)]
    return found


def run_mutant(kind: str, i: int, ws: Path) -> None:
    fmt, _, name, commands = KINDS[kind]
    rng = random.Random(f"{kind}-{i}")
    all_seeds = seeds(kind, ws)
    seed_name, text = all_seeds[i % len(all_seeds)]
    what, data = mutant(text, fmt, rng)
    f = ws / name
    f.write_bytes(data)
    if kind == "agents.csv":
        shutil.copy(ROOT / "docs" / "figures" / "paper" / "experiment.json",
                    ws / "exp" / "experiment.json")
    elif kind == "experiment.json":
        shutil.copy(ROOT / "tests" / "experiment" / "data" / "agents.csv",
                    ws / "exp" / "agents.csv")
    shown = data[:300].decode("utf-8", "replace") + ("..." if len(data) > 300 else "")
    for template in commands:
        argv = [a.format(f=f, ws=ws, engine=ENGINES[i % 2], infer=INFER.get(seed_name))
                for a in template]
        try:
            with deadline(SECONDS), memory_cap(MEMORY):
                r = CliRunner().invoke(main, argv)
        except Expired as e:
            pytest.fail(f"{kind} mutant {i} of {seed_name} ({what}): ucc {' '.join(argv)}: "
                        f"{e}\n--- mutant ({len(data)} bytes)\n{shown}")
        found = problems(r)
        assert not found, (
            f"{kind} mutant {i} of {seed_name} ({what}): ucc {' '.join(argv)}: "
            f"{'; '.join(found)}\n--- output\n{r.output[-2000:]}\n"
            f"--- mutant ({len(data)} bytes)\n{shown}")


CASES = [(kind, i) for kind, (_, n, _, _) in KINDS.items() for i in range(n * ROUNDS)]


@pytest.mark.parametrize("kind, i", CASES, ids=[f"{k}-{i}" for k, i in CASES])
def test_a_mutant_ends_in_success_or_a_diagnostic(workspace, kind, i):
    run_mutant(kind, i, workspace)


# ------------------------------------------------------------------ capped processes
def _alias_bomb_network(where: str) -> str:
    """ring_relay.yaml with an alias bomb: its description defines nine levels of nine
    aliases each (&a8 is 387,420,489 integers once expanded), and a dense connection's
    weight matrix or the relays' initial ``held`` is *a8."""
    levels = ["&a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    levels += [f"&a{k} [{', '.join([f'*a{k - 1}'] * 9)}]" for k in range(1, 9)]
    text = (PROGRAMS / "ring_relay.yaml").read_text()
    text = re.sub(r"^description: .*$", f"description: [{', '.join(levels)}]", text,
                  count=1, flags=re.MULTILINE)
    if where == "weight":
        return text.replace("to: R.emit, type: one_to_one, weight: 1}",
                            "to: R.emit, type: dense, weight: *a8}", 1)
    return text.replace('held: "seed * 100 + i"', "held: *a8", 1)


def _deep_source() -> str:
    return "neuron n\nout o\nstate x = 0\nx = " + "(" * 100_000 + "1" + ")" * 100_000 + "\n"


def _huge_policy() -> str:
    import json
    p = falling_policy(0.5)
    p["q"][0] = list(range(200_000))
    p["q"][1][0] = 1
    return json.dumps(p).replace("[1, ", f"[{'9' * 5000}, ", 1)


# name -> (the file in the workspace, a function of no arguments making its text, the
# command): each must end in exit status 1 with a coded diagnostic
BOMBS = {
    "an alias bomb as weights": ("net/bomb.yaml", lambda: _alias_bomb_network("weight"),
                                 ["run", "{f}", "--steps", "2", "--engine", "batched"]),
    "an alias bomb as initial values": ("net/bomb.yaml", lambda: _alias_bomb_network("init"),
                                    ["run", "{f}", "--steps", "2", "--engine", "reference"]),
    "a billion neurons": ("net/bomb.yaml",
                          lambda: "populations:\n  R: {program: relay.uc, size: 1000000000}\n",
                          ["run", "{f}", "--steps", "2", "--engine", "batched"]),
    "16 million agents": ("net/bomb.yaml", lambda: (
        "agents: 16000000\npopulations:\n  R: {program: relay.uc, size: 9}\n"),
        ["run", "{f}", "--steps", "2", "--engine", "batched"]),
    "a dense connection of 67 million synapses": ("net/bomb.yaml", lambda: (
        "populations:\n  A: {program: relay.uc, size: 8192}\n"
        "  B: {program: relay.uc, size: 8192}\n"
        "connections:\n  - {from: A.held_out, to: B.value, type: dense, weight: 1}\n"),
        ["map", "{f}"]),
    "a source nested 100,000 deep": ("net/bomb.uc", _deep_source,
                                     ["compile", "{f}", "-o", "{ws}/out.ucx"]),
    "a policy of 200,000 values and a 5,000-digit one": ("bomb.json", _huge_policy,
                                                ["eval", "{f}", "--trials", "1"]),
}


def capped_ucc(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    """``python -m ucc argv`` in a process of at most 2 GiB of address space, killed
    after a minute."""
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
    env = {k: v for k, v in os.environ.items() if k != "UCC_TRACEBACK"}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    return subprocess.run([sys.executable, "-m", "ucc", *argv], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=60, preexec_fn=limit,
                          check=False)


@pytest.mark.parametrize("name", BOMBS)
def test_bombs_are_refused_in_a_capped_process(workspace, name):
    file_name, make, template = BOMBS[name]
    f = workspace / file_name
    f.write_text(make())
    argv = [a.format(f=f, ws=workspace) for a in template]
    r = capped_ucc(argv, workspace)
    out = r.stdout + r.stderr
    assert r.returncode == 1, out[-2000:]
    assert re.search(r"error\[E\d{4}\]", out) and "E0999" not in out, out[-2000:]
    assert "E0919" not in out, out[-2000:]      # refused before allocating, not out of memory
    assert "Traceback" not in out and not repeated_names(out), out[-2000:]


def test_the_first_network_mutants_that_load_run_on_the_default_engine(workspace):
    # the in-process fuzz uses the batched and reference engines; here the engine ucc
    # picks (a C or C++ one where a compiler works) runs two mutants that load
    fmt, _, name, _ = KINDS["network"]
    ring = [("ring_relay.yaml", (PROGRAMS / "ring_relay.yaml").read_text())]
    ran = 0
    for i in range(200):
        what, data = mutant(ring[0][1], fmt, random.Random(f"default-engine-{i}"))
        (workspace / name).write_bytes(data)
        if CliRunner().invoke(main, ["map", str(workspace / name)]).exit_code != 0:
            continue
        r = capped_ucc(["run", str(workspace / name), "--steps", "3"], workspace)
        out = r.stdout + r.stderr
        assert r.returncode in (0, 1) and "E0999" not in out and "Traceback" not in out \
            and "E0919" not in out, (
            f"default-engine mutant {i} ({what}): {out[-2000:]}\n--- mutant\n"
            f"{data[:300].decode('utf-8', 'replace')}")
        if r.returncode == 1:
            assert re.search(r"error\[E\d{4}\]", out), out[-2000:]
        ran += 1
        if ran == 2:
            break
    assert ran == 2

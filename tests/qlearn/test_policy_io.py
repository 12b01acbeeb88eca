"""--save-policy / --policy: round trip, and clean errors for bad input."""
import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from ucc.baseline.qlearn import Config, train
from ucc.cli import main
from ucc.policyfile import write

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
TRAIN, INFER = str(PROGRAMS / "qlearn.yaml"), str(PROGRAMS / "qlearn-infer.yaml")
NETS = {"paper": (TRAIN, INFER, [-1372, -686, 1, 687, 1373]),
        "tuned": (str(PROGRAMS / "qlearn-tuned.yaml"), str(PROGRAMS / "qlearn-tuned-infer.yaml"),
                  [-572, -286, 0, 286, 572])}


def run(*args):
    return CliRunner().invoke(main, ["run", *args])


@pytest.mark.parametrize("disc", NETS)
def test_train_save_then_play_in_the_vm(tmp_path, disc):
    train_net, infer_net, theta_t = NETS[disc]
    p = tmp_path / "p.json"
    r = run(train_net, "--updates", "60", "--save-policy", str(p))
    assert r.exit_code == 0, r.output
    pol = json.loads(p.read_text())
    assert pol["format"] == "ucc-policy/1" and len(pol["q"][0]) == 72
    assert pol["edges"][0] == [t / 4096 for t in theta_t]
    assert pol["discretization"] == disc
    r = run(infer_net, "--policy", str(p), "--steps", "400")
    assert r.exit_code == 0, r.output
    assert "episodes, mean score" in r.output


@pytest.mark.parametrize("disc", NETS)
def test_cpu_policies_play_in_the_vm_of_their_discretization(tmp_path, disc):
    p = tmp_path / "cpu.json"
    pol = train(Config(updates=200, int_round="nearest", clamp=True,
                       discretization=disc), 0).policy()
    write(p, pol)
    r = run(NETS[disc][1], "--policy", str(p), "--steps", "40")
    assert r.exit_code == 0, r.output
    other = NETS["tuned" if disc == "paper" else "paper"][1]
    r = run(other, "--policy", str(p), "--steps", "4")
    assert r.exit_code == 1 and "discretization" in r.output, r.output


def test_bad_policies_are_diagnosed(tmp_path):
    good = tmp_path / "g.json"
    assert run(TRAIN, "--updates", "5", "--save-policy", str(good)).exit_code == 0
    d = json.loads(good.read_text())
    cases = {
        "missing.json": None,
        "notjson.json": "{not json",
        "edges.json": json.dumps({**d, "edges": [[-0.2, -0.1, 0.0, 0.1, 0.2], d["edges"][1]]}),
        "float.json": json.dumps({**d, "q": [[0.5] * 72, [0] * 72]}),
        "range.json": json.dumps({**d, "q": [[300] * 72, [0] * 72]}),
    }
    for name, text in cases.items():
        f = tmp_path / name
        if text is not None:
            f.write_text(text)
        r = run(INFER, "--policy", str(f), "--steps", "4")
        assert r.exit_code == 1, (name, r.output)
        assert "Traceback" not in r.output and name in r.output, (name, r.output)


def test_unwritable_policy_target(tmp_path):
    r = run(TRAIN, "--updates", "2", "--save-policy", str(tmp_path / "no" / "such" / "p.json"))
    assert r.exit_code == 1 and "Traceback" not in r.output
    f = tmp_path / "file"
    f.write_text("x")
    r = run(TRAIN, "--updates", "2", "--agents", "2", "--save-policy", str(f))
    assert r.exit_code == 1 and "folder" in r.output

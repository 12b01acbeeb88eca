"""--save-policy / --policy: round trip, and clean errors for bad input."""
import json
from pathlib import Path

from click.testing import CliRunner

from ucc.cli import main

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
TRAIN, INFER = str(PROGRAMS / "qlearn.yaml"), str(PROGRAMS / "qlearn-infer.yaml")


def run(*args):
    return CliRunner().invoke(main, ["run", *args])


def test_train_save_then_play_in_the_vm(tmp_path):
    p = tmp_path / "p.json"
    r = run(TRAIN, "--updates", "60", "--save-policy", str(p))
    assert r.exit_code == 0, r.output
    pol = json.loads(p.read_text())
    assert pol["format"] == "ucc-policy/1" and len(pol["q"][0]) == 72
    assert pol["edges"][0] == [-572 / 4096, -286 / 4096, 0.0, 286 / 4096, 572 / 4096]
    r = run(INFER, "--policy", str(p), "--steps", "400")
    assert r.exit_code == 0, r.output
    assert "episodes, mean score" in r.output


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

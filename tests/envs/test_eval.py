"""`ucc eval POLICY.json...`: greedy play, the summary, and clear errors on bad input."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.support.golden import run_cli
from tests.support.policies import falling_policy
from ucc.baseline.evaluate import evaluate
from ucc.policyfile import read


def test_good_policy_solves_cartpole_v0(good_policy):
    r = run_cli(["eval", str(good_policy)])
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0] == "CartPole-v0: 100 trials per policy, seed 0, solved = mean >= 195"
    assert lines[1].split() == [str(good_policy), "mean", "200.00", "min", "200", "max",
                                "200", "solved"]
    assert lines[2] == "1 policy: 1 solved (100%), mean of means 200.00"


def test_folder_json_and_summary(good_policy, so_so_policy, tmp_path):
    (tmp_path / "notes.txt").write_text("not a policy")         # ignored: not *.json
    r = run_cli(["eval", str(tmp_path), "--trials", "20", "--seed", "3",
                 "--format", "json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["format"] == "ucc-eval/1" and d["env"] == "CartPole-v0"
    assert d["trials"] == 20 and d["seed"] == 3 and d["reward_threshold"] == 195.0
    files = [p["file"] for p in d["policies"]]
    assert files == [str(good_policy), str(so_so_policy)]          # sorted
    good, so_so = d["policies"]
    assert good["solved"] and good["mean"] == 200.0
    assert not so_so["solved"] and so_so["min"] <= so_so["mean"] <= so_so["max"]
    assert d["summary"] == {"policies": 2, "solved": 1,
                            "mean_of_means": (good["mean"] + so_so["mean"]) / 2}
    # the same numbers as the library call (same seed: same start states, same ties)
    ev = evaluate(read(so_so_policy), trials=20, seed=3)
    assert so_so["mean"] == ev.mean and so_so["min"] == min(ev.scores)


def test_v1_uses_its_threshold(so_so_policy):
    r = run_cli(["eval", str(so_so_policy), "--env", "CartPole-v1", "--trials", "5"])
    assert r.exit_code == 0, r.output
    assert "solved = mean >= 475" in r.stdout and "not solved" in r.stdout


def test_vm_env_and_gymnasium_give_similar_scores(good_policy, so_so_policy):
    """The same policies in ucc/CartPole-v0 (the VM) and gymnasium's CartPole-v0."""
    r = run_cli(["eval", str(good_policy), str(so_so_policy), "--trials", "40",
                 "--env", "ucc/CartPole-v0", "--format", "json"])
    assert r.exit_code == 0, r.output
    vm = {Path(p["file"]).name: p for p in json.loads(r.stdout)["policies"]}
    assert vm["good.json"]["mean"] == 200.0 and vm["good.json"]["solved"]
    gym_mean = evaluate(read(so_so_policy), trials=40, seed=0).mean
    assert 150 < vm["so_so.json"]["mean"] < 200
    assert abs(vm["so_so.json"]["mean"] - gym_mean) < 20


BAD = {
    "not_json.json": ("{\"format\": \"ucc-policy/1\",\n  \"q\": [1, 2,, 3]}\n",
                      r"not_json.json:2:\d+: error\[E0920\]: .*not valid JSON"),
    "format.json": (json.dumps({"format": "ucc-policy/2"}), r"'format' must be"),
    "list.json": ("[1, 2, 3]", r"expected a JSON object"),
    "edges.json": (None, r"edges\[1\] \(theta_dot\): expected a list of 11 numbers"),
    "q.json": (None, r"q\[1\] must be a list of 72 numbers"),
    "nan.json": (None, r"q\[0\]\[5\]: expected a finite number"),
    "binary.json": (b"\xff\xfe\x00", r"E0910.*not UTF-8"),
}


def _bad_file(tmp_path, name):
    text, _ = BAD[name]
    p = tmp_path / name
    if text is None:
        d = falling_policy(1.0)
        if name == "edges.json":
            d["edges"][1] = d["edges"][1][:10]
        elif name == "q.json":
            d["q"][1] = d["q"][1][:71]
        else:
            d["q"][0][5] = float("nan")
        text = json.dumps(d)
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    return p


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_policy_file_is_a_clear_error(tmp_path, name):
    p = _bad_file(tmp_path, name)
    r = run_cli(["eval", str(p)])
    assert r.exit_code == 1 and "Traceback" not in r.output and r.stdout == ""
    assert str(p) in r.stderr
    import re
    assert re.search(BAD[name][1], r.stderr), r.stderr


def test_missing_file_directory_and_empty_folder(tmp_path, good_policy):
    missing = tmp_path / "nope.json"
    empty = tmp_path / "empty"
    empty.mkdir()
    r = run_cli(["eval", str(good_policy), str(missing), str(empty)])
    assert r.exit_code == 1 and r.stdout == "" and "Traceback" not in r.output
    assert f"error[E0910]: {missing}: no such file" in r.stderr
    assert f"error[E0920]: {empty}: no *.json policy files in this folder" in r.stderr


def test_errors_as_json(tmp_path):
    r = run_cli(["eval", str(tmp_path / "nope.json"), "--format", "json"])
    assert r.exit_code == 1
    (d,) = json.loads(r.stdout)["diagnostics"]
    assert d["code"] == "E0910" and "nope.json" in d["message"]


@pytest.mark.parametrize("argv", [["eval"], ["eval", "x.json", "--trials", "0"],
                                  ["eval", "x.json", "--env", "MountainCar-v0"],
                                  ["eval", "x.json", "--seed", "-1"]])
def test_bad_usage_exits_2(argv):
    r = run_cli(argv)
    assert r.exit_code == 2 and "Traceback" not in r.output


def test_listed_in_help():
    assert "  eval " in run_cli(["--help"]).stdout
    h = run_cli(["eval", "--help"]).stdout
    for opt in ("--trials", "--seed", "--env", "--format", "ucc/CartPole-v1"):
        assert opt in h

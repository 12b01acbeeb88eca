"""ucc experiment: argument checks before any work, the resumable agents.csv, the
local and dask executors giving the same rows."""
from __future__ import annotations

import csv
import json
import os

import pytest
from click.testing import CliRunner

from ucc.cli import main
from ucc.experiment import runner
from ucc.experiment.runner import COLUMNS, ExperimentError, read_rows

TINY = ["--agents", "2", "--budgets", "200,400", "--trials", "3", "--workers", "1",
        "--no-progress"]


def invoke(*args):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


def keyed(rows):
    """Rows without the wall-clock column, keyed by (platform, budget, seed)."""
    return {(r["platform"], r["budget"], r["seed"]):
            {k: v for k, v in r.items() if k != "train_seconds"} for r in rows}


def test_budgets_and_platforms():
    assert runner.parse_budgets("10000:100000:10000") == list(range(10000, 100001, 10000))
    assert runner.parse_budgets("5,7") == [5, 7]
    for bad in ("0", "0:10:5", "10:1:1", "a:b:c", "5:10:0", "5,5", "-3"):
        with pytest.raises(ExperimentError):
            runner.parse_budgets(bad)
    assert runner.parse_platforms("vm,cpu") == ["vm", "cpu"]
    with pytest.raises(ExperimentError, match="unknown platform"):
        runner.parse_platforms("vm,gpu")


@pytest.mark.parametrize("args, message", [
    (["--budgets", "0"], "positive"),
    (["--budgets", "1000:10"], "START:STOP:STEP"),
    (["--platform", "tpu"], "unknown platform"),
    (["--agents", "0"], "at least one agent"),
    (["--executor", "dask"], "--scheduler"),
])
def test_bad_arguments_fail_before_work(tmp_path, args, message):
    out = tmp_path / "exp"
    r = invoke("experiment", "--out", str(out), *args)
    assert r.exit_code == 1
    assert message in r.output and "Traceback" not in r.output
    assert not (out / "agents.csv").exists()


def test_unwritable_and_foreign_folders(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    r = invoke("experiment", "--out", str(f / "sub"), *TINY, "--platform", "cpu")
    assert r.exit_code == 1 and "E0930" in r.output and "Traceback" not in r.output
    if os.geteuid() != 0:                        # root may write anywhere
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        r = invoke("experiment", "--out", str(ro), *TINY, "--platform", "cpu")
        assert r.exit_code == 1 and "not writable" in r.output
    out = tmp_path / "exp"
    out.mkdir()
    (out / "experiment.json").write_text(json.dumps(
        {**runner.Params(agents=7).to_json()}))
    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu")
    assert r.exit_code == 1 and "another experiment" in r.output
    assert not (out / "agents.csv").exists()


def test_cpu_rows_resume_after_a_kill(tmp_path):
    out = tmp_path / "exp"
    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu")
    assert r.exit_code == 0, r.output
    path = out / "agents.csv"
    rows = read_rows(path)
    # 2 budgets x 2 agents + 2 random-policy rows
    assert len(rows) == 6
    assert {(r["platform"], r["budget"]) for r in rows} == \
        {("cpu", 200), ("cpu", 400), ("random", 0)}
    with open(path, newline="") as f:
        assert next(csv.reader(f)) == COLUMNS
    for r in rows:
        assert (out / r["policy"]).is_file()
        assert r["policy"] == f"policies/{r['platform']}/{r['budget']}/seed-{r['seed']}.json"
        assert r["eval_seed"] == runner.EVAL_SEED_BASE + r["seed"]
    assert {r["seed"] for r in rows} == {0, 1}
    full = keyed(rows)

    # simulate a kill: the last row lost and the one before half-written
    lines = path.read_bytes().splitlines(keepends=True)
    path.write_bytes(b"".join(lines[:-2]) + lines[-2][:17])
    assert len(read_rows(path)) == 4
    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu")
    assert r.exit_code == 0, r.output
    assert "4 done, 2 to do" in r.output
    again = read_rows(path)
    assert len(again) == 6 and keyed(again) == full
    assert path.read_bytes().endswith(b"\n")
    assert len(path.read_text().splitlines()) == 7        # header + 6, no fragment

    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu")
    assert "nothing to do" in r.output and len(read_rows(path)) == 6


def test_vm_chunks_are_the_agents_of_one_simulation(tmp_path):
    """Agent k of a chunk is the agent of seed S+k: chunking does not change rows."""
    a, b = tmp_path / "a", tmp_path / "b"
    args = ["--agents", "3", "--budgets", "150", "--trials", "2", "--workers", "1",
            "--no-progress", "--platform", "vm", "--seed", "5"]
    assert invoke("experiment", "--out", str(a), *args, "--chunk", "3").exit_code == 0
    assert invoke("experiment", "--out", str(b), *args, "--chunk", "2").exit_code == 0
    ra, rb = read_rows(a / "agents.csv"), read_rows(b / "agents.csv")
    assert keyed(ra) == keyed(rb)
    vm = [r for r in ra if r["platform"] == "vm"]
    assert sorted(r["seed"] for r in vm) == [5, 6, 7]
    assert all(r["updates"] == 150 for r in vm)
    meta = json.loads((a / vm[0]["policy"]).read_text())
    assert meta["platform"] == "vm" and meta["seed"] == vm[0]["seed"]


def test_dask_executor_gives_the_local_rows(tmp_path):
    pytest.importorskip("distributed")
    from distributed import LocalCluster
    args = ["--agents", "2", "--budgets", "200,300", "--trials", "2", "--no-progress",
            "--platform", "cpu"]
    local = tmp_path / "local"
    assert invoke("experiment", "--out", str(local), *args, "--workers", "1").exit_code == 0
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                      dashboard_address=None) as cluster:
        remote = tmp_path / "dask"
        r = invoke("experiment", "--out", str(remote), *args, "--executor", "dask",
                   "--scheduler", cluster.scheduler_address)
        assert r.exit_code == 0, r.output
    assert keyed(read_rows(local / "agents.csv")) == keyed(read_rows(remote / "agents.csv"))


def test_dask_unreachable_scheduler(tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    from ucc.experiment import executors
    monkeypatch.setattr(executors, "CONNECT_TIMEOUT", 1)
    r = invoke("experiment", "--out", str(tmp_path / "x"), "--agents", "1", "--platform",
               "cpu", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9")
    assert r.exit_code == 1 and "cannot connect" in r.output


def test_sigkill_then_resume(tmp_path):
    """A real kill -9 mid-run: the rerun completes the grid, no row lost or repeated."""
    import signal
    import subprocess
    import sys
    import time
    out = tmp_path / "exp"
    cmd = [sys.executable, "-m", "ucc.cli", "experiment", "--out", str(out), "--agents", "8",
           "--budgets", "15000", "--platform", "cpu", "--trials", "3", "--workers", "1",
           "--no-progress"]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    csv_path = out / "agents.csv"
    t0 = time.time()
    while time.time() - t0 < 30:
        if csv_path.exists() and len(csv_path.read_bytes().splitlines()) >= 4:
            break
        time.sleep(0.02)
    p.send_signal(signal.SIGKILL)
    p.wait()
    before = len(read_rows(csv_path))
    assert before >= 3
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = read_rows(csv_path)
    keys = [(x["platform"], x["budget"], x["seed"]) for x in rows]
    assert len(keys) == len(set(keys)) == 16
    if before < 16:
        assert f"{before} done" in r.stderr


def test_progress_bar(tmp_path):
    r = invoke("experiment", "--out", str(tmp_path / "p"), "--agents", "1", "--budgets",
               "100", "--platform", "cpu", "--trials", "1", "--workers", "1", "--progress")
    assert r.exit_code == 0 and "2/2" in r.output and "agent" in r.output


def test_discretization_is_recorded_named_and_checked(tmp_path):
    import json
    from ucc.policyfile import read
    for disc in ("paper", "tuned"):
        out = tmp_path / disc
        r = invoke("experiment", "--out", str(out), *TINY, "--platform", "vm,cpu",
                   "--discretization", disc)
        assert r.exit_code == 0, r.output
        meta = json.loads((out / "experiment.json").read_text())
        assert meta["discretization"] == disc
        assert meta["network"] == {"paper": "programs/qlearn.yaml",
                                   "tuned": "programs/qlearn-tuned.yaml"}[disc]
        for row in read_rows(out / "agents.csv"):
            assert read(out / row["policy"]).discretization == disc
        rep = invoke("report", str(out), "--no-figures")
        assert f"Discretization: `{disc}`" in rep.output
    # resuming with the other discretization, or a network of the other one: refused
    r = invoke("experiment", "--out", str(tmp_path / "paper"), *TINY, "--platform", "cpu",
               "--discretization", "tuned")
    assert r.exit_code == 1 and "discretization is 'paper'" in r.output
    r = invoke("experiment", "--out", str(tmp_path / "x"), *TINY, "--platform", "vm",
               "--discretization", "tuned", "--network", "programs/qlearn.yaml")
    assert r.exit_code == 1 and "discretizes 'paper'" in r.output
    # a folder of before the option reads as tuned
    old = tmp_path / "tuned" / "experiment.json"
    meta = json.loads(old.read_text())
    del meta["discretization"]
    old.write_text(json.dumps(meta))
    r = invoke("experiment", "--out", str(tmp_path / "tuned"), *TINY, "--platform", "vm,cpu",
               "--discretization", "tuned")
    assert r.exit_code == 0, r.output
    assert "Discretization: `tuned`" in invoke("report", str(tmp_path / "tuned"),
                                              "--no-figures").output


def test_independent_seeding_gives_each_budget_its_own_agents(tmp_path):
    params = runner.Params(agents=3, budgets=[200, 400, 600], seeding="independent", seed=5)
    assert [params.seeds(b) for b in params.budgets] == [[5, 6, 7], [8, 9, 10], [11, 12, 13]]
    assert runner.Params(agents=3, budgets=[200, 400], seed=5).seeds(400) == [5, 6, 7]
    out = tmp_path / "ind"
    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu",
               "--seeding", "independent")
    assert r.exit_code == 0, r.output
    rows = read_rows(out / "agents.csv")
    by: dict = {}
    for row in rows:
        by.setdefault((row["platform"], row["budget"]), []).append((row["seed"],
                                                                    row["eval_seed"]))
    by = {k: sorted(v) for k, v in by.items()}
    # training seeds differ per budget; the evaluation start states stay the agent's
    assert by[("cpu", 200)] == [(0, 1_000_000), (1, 1_000_001)]
    assert by[("cpu", 400)] == [(2, 1_000_000), (3, 1_000_001)]
    assert by[("random", 0)] == [(0, 1_000_000), (1, 1_000_001)]
    assert json.loads((out / "experiment.json").read_text())["seeding"] == "independent"
    # the same folder refuses paired seeding
    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu")
    assert r.exit_code == 1 and "seeding is 'independent'" in r.output


def test_cpu_switches_and_ties_are_parsed_recorded_and_used(tmp_path):
    from ucc.policyfile import read
    assert runner.parse_cpu_switches(["early_stop=off", "epsilon-score=last",
                                      "div8=on"]) == {"early_stop": False,
                                                      "epsilon_score": "last"}
    assert runner.parse_cpu_switches(["int_round=nearest"]) == {"int_round": "nearest"}
    for bad, msg in ((["early_stop"], "KEY=VALUE"), (["early_stop=maybe"], "on or off"),
                     (["resets=numpy"], "one of gym, chip"), (["clamp=on", "clamp=off"],
                                                              "set twice"),
                     (["erly_stop=off"], "did you mean 'early_stop'")):
        with pytest.raises(ExperimentError, match=msg):
            runner.parse_cpu_switches(bad)
    out = tmp_path / "sw"
    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu", "--ties", "left",
               "--cpu", "early_stop=off", "--cpu", "resets=chip")
    assert r.exit_code == 0, r.output
    assert "cpu early_stop=off, cpu resets=chip" in r.output and "ties left" in r.output
    meta = json.loads((out / "experiment.json").read_text())
    assert meta["cpu"] == {"early_stop": False, "resets": "chip"} and meta["ties"] == "left"
    rows = read_rows(out / "agents.csv")
    for row in rows:
        pol = read(out / row["policy"])
        if row["platform"] == "cpu":
            assert pol.meta["switches"]["resets"] == "chip"
            assert pol.meta["switches"]["early_stop"] is False
    # the random policy is judged with a coin even under --ties left: its scores vary,
    # where always pushing left would end every trial within a few steps alike
    rnd = [r for r in rows if r["platform"] == "random"]
    assert any(r["max_score"] > r["min_score"] for r in rnd) or \
        any(r["mean_score"] > 15 for r in rnd)


def test_folders_of_before_the_new_parameters_resume(tmp_path):
    out = tmp_path / "old"
    assert invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu").exit_code == 0
    meta = json.loads((out / "experiment.json").read_text())
    for key in ("seeding", "ties", "cpu"):
        del meta[key]
    (out / "experiment.json").write_text(json.dumps(meta))
    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu")
    assert r.exit_code == 0 and "nothing to do" in r.output, r.output
    r = invoke("experiment", "--out", str(out), *TINY, "--platform", "cpu", "--ties", "left")
    assert r.exit_code == 1 and "ties is 'random'" in r.output


def test_paper_grid_smoke(tmp_path):
    """CI's small version of the committed paper grid (docs/reproduction.md): both
    platforms at two of the paper's budgets, then the report with its verdict table."""
    out = tmp_path / "paper"
    r = invoke("experiment", "--out", str(out), "--agents", "3", "--budgets", "10000,50000",
               "--trials", "5", "--workers", "1", "--no-progress")
    assert r.exit_code == 0, r.output
    rows = read_rows(out / "agents.csv")
    assert len(rows) == 3 * (2 * 2 + 1)
    rep = invoke("report", str(out), "--no-figures", "--against", str(out))
    assert rep.exit_code == 0, rep.output
    text = rep.output
    assert "### Every number the paper states" in text
    for line in ("| VM | Success rate | 50,000 | 36 |", "| CPU | Best agent | 10,000 | 200.00 |",
                 "| VM | All agents | 50,000 | 167.03 |"):
        assert line in text
    verdict_rows = [ln for ln in text.split("### Every number", 1)[1].split("\n\n")[2]
                    .splitlines()[2:]]
    assert len(verdict_rows) == 4                     # the paper's numbers at 10k and 50k
    assert all(ln.split(" | ")[6] in ("inside", "outside", "equal", "differs")
               for ln in verdict_rows)
    # against itself: every difference is zero and every p is 1
    section = text.split("### Against", 1)[1]
    assert section.count("| +0 | 1.000 |") == 4

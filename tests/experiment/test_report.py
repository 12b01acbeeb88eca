"""ucc report reproduces its table from a committed agents.csv; the PNG is a real,
non-blank image; ucc render writes a multi-frame GIF."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
from click.testing import CliRunner

from ucc.cli import main
from ucc.experiment.report import wilson

DATA = Path(__file__).parent / "data"


def invoke(*args):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


def test_report_table_and_figure(tmp_path):
    shutil.copy(DATA / "agents.csv", tmp_path / "agents.csv")
    r = invoke("report", str(tmp_path))
    assert r.exit_code == 0, r.output
    golden = (DATA / "report.md").read_text(encoding="utf-8")
    assert (tmp_path / "report.md").read_text(encoding="utf-8") == golden
    assert r.output.strip() == golden.strip()
    assert "| 50,000 | 6 |" in golden and "167.03" in golden and "193.01" in golden

    import matplotlib.image as mpimg
    img = mpimg.imread(tmp_path / "figures" / "fig5.png")
    assert img.shape[:2] == (1200, 900)
    assert img[..., :3].std() > 0.05                       # not blank
    assert len(np.unique(img[..., :3].reshape(-1, 3), axis=0)) > 20


def test_report_errors(tmp_path):
    r = invoke("report", str(tmp_path))
    assert r.exit_code == 1 and "no agents.csv" in r.output and "Traceback" not in r.output


def test_wilson():
    lo, hi = wilson(36, 100)
    assert 0.27 < lo < 0.28 and 0.45 < hi < 0.46
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == 1.0


def _policy(tmp_path):
    from ucc.experiment.runner import random_policy
    from ucc.policyfile import write
    p = tmp_path / "p.json"
    pol = random_policy(0)
    # push toward the fall: a policy that survives a little
    pol.q = [[1 if (s // 12) < 3 else 0 for s in range(72)],
             [0 if (s // 12) < 3 else 1 for s in range(72)]]
    write(p, pol)
    return p


def test_render_gif(tmp_path):
    from PIL import Image
    p = _policy(tmp_path)
    for env, extra in (("CartPole-v0", []), ("ucc/CartPole-v0", ["--random", "0.2"])):
        gif = tmp_path / f"{env.replace('/', '_')}.gif"
        r = invoke("render", str(p), "-o", str(gif), "--env", env, "--max-steps", "30",
                   *extra)
        assert r.exit_code == 0, r.output
        im = Image.open(gif)
        assert im.format == "GIF" and im.size == (300, 200)
        assert im.n_frames > 5
        im.seek(im.n_frames - 1)
        assert np.asarray(im.convert("RGB")).std() > 5


def test_render_errors(tmp_path):
    p = _policy(tmp_path)
    r = invoke("render", str(p), "-o", str(tmp_path / "x.png"))
    assert r.exit_code == 1 and ".gif" in r.output
    r = invoke("render", str(tmp_path / "missing.json"), "-o", str(tmp_path / "x.gif"))
    assert r.exit_code == 1 and "Traceback" not in r.output


def test_without_the_plot_extra_the_commands_name_it(tmp_path, monkeypatch):
    """matplotlib and pillow are the ``plot`` extra: without them (simulated: their import
    fails) ucc report's figures and ucc render stop with an error naming
    ``pip install 'ucc[plot]'``; ``ucc report --no-figures`` still writes the table."""
    import sys
    shutil.copy(DATA / "agents.csv", tmp_path / "agents.csv")
    p = _policy(tmp_path)
    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")
                 or m == "PIL" or m.startswith("PIL.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)     # import matplotlib fails
    monkeypatch.setitem(sys.modules, "PIL", None)
    r = invoke("report", str(tmp_path))
    assert r.exit_code == 1 and "Traceback" not in r.output
    assert "error[E0911]: ucc report's figures needs matplotlib" in r.stderr
    assert "pip install 'ucc[plot]'" in r.stderr and "--no-figures" in r.stderr
    assert not (tmp_path / "report.md").exists()
    r = invoke("report", str(tmp_path), "--no-figures")
    assert r.exit_code == 0 and (tmp_path / "report.md").exists(), r.output
    r = invoke("render", str(p), "-o", str(tmp_path / "x.gif"))
    assert r.exit_code == 1 and "Traceback" not in r.output
    assert "ucc render needs pillow, which is not installed: pip install 'ucc[plot]'" \
        in r.stderr
    assert not (tmp_path / "x.gif").exists()


def _best_cells(text):
    """The best-agent cell of every table row of a report."""
    head = "| updates | agents | success % | paper | best agent |"
    cells, col = [], None
    for line in text.splitlines():
        if line.startswith(head):
            col = [c.strip() for c in line.strip("|").split("|")].index("best agent")
        elif not line.startswith("|"):
            col = None                                  # the end of a per-budget table
        elif col is not None and not line.startswith("|---"):
            cells.append(line.strip("|").split("|")[col].strip())
    return cells


def test_best_agent_has_no_degenerate_interval():
    """The best agent is the sample maximum: a bootstrap interval of it always ended at
    the observed best (e.g. "138.00 [68.2, 138.0]").  It is now reported without an
    interval, with its seed, and the legend says so."""
    from ucc.experiment.report import markdown, metrics, summarise
    from ucc.experiment.runner import read_rows
    m = metrics([20.0, 80.0, 138.0, 60.0], [False] * 4, np.random.default_rng(0))
    assert m["best"][0] == 138.0 and np.isnan(m["best"][1]) and np.isnan(m["best"][2])
    summary = summarise(read_rows(DATA / "agents.csv"))
    text = markdown(summary)
    cells = _best_cells(text)
    assert len(cells) == 2 * 6
    for cell in cells:
        assert "[" not in cell, cell
        value, seed = cell.split(" (seed ")
        assert float(value) > 0 and seed.rstrip(")").isdigit()
    legend = text.splitlines()[0]
    assert "Best agent" in legend and "no interval" in legend
    for key, m in summary.items():                          # the seed is the best agent's
        rows = [r for r in read_rows(DATA / "agents.csv")
                if (r["platform"], r["budget"]) == key]
        assert max(r["mean_score"] for r in rows) == m["best"][0]
        assert [r["mean_score"] for r in rows if r["seed"] == m["best_seed"]] == [m["best"][0]]


def test_committed_record_builds_the_documented_table_and_figure(tmp_path):
    """docs/reproduction.md's tables and Fig. 5 are `ucc report` of the committed
    records (the paper grid and the tuned one): the records still build them, the
    tables in the document are that output, and its table of the measured causes is
    benchmarks.causes' of the committed cause records."""
    root = Path(__file__).parents[2]
    doc = (root / "docs" / "reproduction.md").read_text(encoding="utf-8")
    for record, rows in (("paper", 22), ("", 22)):
        md, png = tmp_path / f"R{record}.md", tmp_path / f"F{record}.png"
        r = invoke("report", str(root / "docs" / "figures" / record), "--md", str(md),
                   "--figure", str(png))
        assert r.exit_code == 0, r.output
        text = md.read_text(encoding="utf-8")
        tables = text.split("\n", 2)[2].strip()             # the legend line is the doc's own
        assert tables in doc, record
        assert all("[" not in c for c in _best_cells(text)) and len(_best_cells(text)) == rows

        import matplotlib.image as mpimg
        img = mpimg.imread(png)
        assert img.shape[:2] == (1200, 900) and img[..., :3].std() > 0.05
    from benchmarks.causes import CAUSES, RECORDS, table
    assert all((RECORDS / c.name / "agents.csv").exists() for c in CAUSES)
    assert table().strip() in doc


def test_fisher_exact_and_the_verdict_table():
    from ucc.experiment.runner import read_rows
    from ucc.experiment.report import fisher_exact, peaks, verdicts
    # Fisher's lady tasting tea: 3 of 4 against 1 of 4, two-sided p = 34/70
    assert abs(fisher_exact(3, 4, 1, 4) - 34 / 70) < 1e-12
    assert fisher_exact(50, 100, 50, 100) == 1.0
    assert fisher_exact(100, 100, 0, 100) < 1e-50
    rows = read_rows(Path(__file__).parents[2] / "docs" / "figures" / "paper" / "agents.csv")
    from ucc.experiment.report import summarise
    summary = summarise(rows)
    v = {(r["platform"], r["metric"], r["budget"]): r for r in verdicts(summary)}
    assert len(v) == 16                             # every number of report.PAPER
    vm50 = v[("vm", "success", 50_000)]
    assert (vm50["ours"], vm50["paper"]) == (47.0, 36.0)
    assert vm50["verdict"] == ("inside" if vm50["lo"] <= 36 <= vm50["hi"] else "outside")
    assert abs(vm50["p"] - fisher_exact(47, 100, 36, 100)) < 1e-12
    assert v[("vm", "best", 40_000)]["verdict"] == "equal"
    assert v[("vm", "success", 60_000)]["paper"] == "≈30"
    pk = {(r["platform"], r["metric"]): r for r in peaks(summary)}
    assert pk[("vm", "success")]["ours"] == max(
        (k for k in summary if k[0] == "vm"), key=lambda k: (summary[k]["success"][0], -k[1]))[1]

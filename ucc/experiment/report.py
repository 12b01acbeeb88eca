"""The paper's metrics from ``DIR/agents.csv`` alone (``ucc report DIR``, the command in
:mod:`ucc.cli.experiment`).

Per platform and budget (the random policy is the 0-update point of both platforms):

success rate   the fraction of agents whose mean over the trials is >= 195 (solved);
               95% Wilson interval
best agent     the highest mean score, and that agent's seed; no interval (see below)
top 50%        the mean score of the best half (n // 2, at least 1) of the agents;
               95% bootstrap interval
all agents     the mean score of all agents; 95% bootstrap interval

Bootstrap intervals are percentile intervals of 2000 resamples from a generator
seeded from (0, platform, budget), so the report is a pure function of agents.csv.  The paper's numbers are
those its text gives (section IV); the others are marked "—".

``verdicts`` sets every number the paper states beside ours: *inside* when the paper's
value lies in our 95% interval, *outside* when not; the best agent (no interval) is
*equal* or *differs*.  A success rate is a binomial sample on both sides (the paper's
100 agents too), so its row also gives the two-sided Fisher exact test of the two
counts: p < 0.05 says the two samples differ, whatever our interval says.  "Near 30%"
is read as 30.

The best agent has no interval.  It is the sample maximum, an order statistic: a
bootstrap resample never holds a value above it, so a percentile interval of it always
ends at the observed best (and is [200, 200] once a few agents reach the ceiling of
200) -- it does not measure any uncertainty.  An interval that would mean something,
for that agent's own expected score, needs its per-trial scores (and would still be
biased upward by the selection of the best of n); agents.csv keeps only each agent's
mean, min and max.  ``metrics`` gives the best agent as (value, nan, nan); the table
shows its value and seed (the lowest seed among ties), the figure no band.
"""
from __future__ import annotations

import math
import zlib
from pathlib import Path

import numpy as np

from .runner import ExperimentError, read_rows

METRICS = ("success", "best", "top50", "all")
TITLES = {"success": "Success rate (%)", "best": "Best agent (no interval)",
          "top50": "Top 50% of agents", "all": "All agents"}
# how each metric's 95% interval is made; None: the metric is reported without one
INTERVALS = {"success": "Wilson", "best": None, "top50": "bootstrap", "all": "bootstrap"}
PLATFORM_NAMES = {"cpu": "CPU", "vm": "VM (Loihi 2 in the paper)"}
# the numbers the paper's text states (section IV-A); (platform, metric) -> {budget: text}
PAPER = {
    ("cpu", "success"): {90_000: 62.0, 100_000: 61.0},
    ("cpu", "best"): {10_000: 200.0},
    ("cpu", "top50"): {40_000: 197.74, 80_000: 200.0, 90_000: 200.0},
    ("cpu", "all"): {90_000: 182.94},
    ("vm", "success"): {50_000: 36.0, **{b: "≈30" for b in range(60_000, 100_001, 10_000)}},
    ("vm", "best"): {40_000: 200.0},
    ("vm", "top50"): {50_000: 193.01},
    ("vm", "all"): {50_000: 167.03},
}
SOLVED = 195.0
B = 2000
PAPER_AGENTS = 100          # per platform and budget (section IV-A)
# where the paper's curves peak (its text): (platform, metric) -> budget
PAPER_PEAKS = {("cpu", "success"): 90_000, ("cpu", "all"): 90_000,
               ("vm", "success"): 50_000, ("vm", "top50"): 50_000, ("vm", "all"): 50_000}


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (0.0 if k == 0 else max(0.0, c - h), 1.0 if k == n else min(1.0, c + h))


def fisher_exact(k1: int, n1: int, k2: int, n2: int) -> float:
    """Two-sided Fisher exact test of k1/n1 against k2/n2: the probability, with the
    margins fixed, of a table at most as likely as the one observed."""
    total, column = n1 + n2, k1 + k2

    def prob(a: int) -> float:
        return math.comb(n1, a) * math.comb(n2, column - a) / math.comb(total, column)

    observed = prob(k1)
    lo, hi = max(0, column - n2), min(n1, column)
    return min(1.0, sum(p for p in map(prob, range(lo, hi + 1))
                        if p <= observed * (1 + 1e-9)))


def _top50(x: np.ndarray, axis=-1) -> np.ndarray:
    n = x.shape[axis]
    k = max(1, n // 2)
    return np.sort(x, axis=axis)[..., n - k:].mean(axis=axis)


def metrics(scores: list[float], solved: list[bool], rng) -> dict:
    x = np.asarray(scores, dtype=float)
    n = len(x)
    k = int(np.sum(solved))
    idx = rng.integers(0, n, size=(B, n))
    boot = x[idx]
    out = {"n": n, "solved": k}
    lo, hi = wilson(k, n)
    out["success"] = (100.0 * k / n, 100.0 * lo, 100.0 * hi)
    out["best"] = (float(x.max()), math.nan, math.nan)      # no interval: see the docstring
    for name, f in (("top50", _top50), ("all", lambda a: a.mean(axis=-1))):
        v = float(f(x[None, :])[0])
        b = f(boot)
        out[name] = (v, float(np.percentile(b, 2.5)), float(np.percentile(b, 97.5)))
        out["_boot_" + name] = b                  # the resampled values, for compare()
    return out


def summarise(rows: list[dict]) -> dict:
    """{(platform, budget): metrics}; the random policy under ("random", 0)."""
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["platform"], r["budget"]), []).append(r)
    out = {}
    for key in sorted(groups, key=lambda k: (k[0], k[1])):
        g = sorted(groups[key], key=lambda r: r["seed"])
        rng = np.random.default_rng([0, zlib.crc32(key[0].encode()), key[1]])
        m = metrics([r["mean_score"] for r in g], [r["solved"] for r in g], rng)
        m["early_stops"] = sum(r["early_stop"] for r in g)
        m["best_seed"] = max(g, key=lambda r: (r["mean_score"], -r["seed"]))["seed"]
        out[key] = m
    return out


def _paper(platform: str, metric: str, budget: int) -> str:
    v = PAPER.get((platform, metric), {}).get(budget)
    if v is None:
        return "—"
    return v if isinstance(v, str) else (f"{v:.0f}" if metric == "success" else f"{v:.2f}")


def _val(m, metric):
    v, lo, hi = m[metric]
    if INTERVALS[metric] is None:
        return (f"{v:.2f} (seed {m['best_seed']})" if "best_seed" in m else f"{v:.2f}")
    if metric == "success":
        return f"{v:.0f} [{lo:.0f}, {hi:.0f}]"
    return f"{v:.2f} [{lo:.1f}, {hi:.1f}]"


def markdown(summary: dict, source: str = "agents.csv",
             discretization: str | None = None) -> str:
    lines = [f"Metrics from `{source}`: ours with 95% intervals (success rate: Wilson; "
             f"top 50% and all agents: bootstrap), the paper's where its text gives them "
             f"(— where it does not).  Scores are means over each agent's greedy "
             f"CartPole-v0 trials; solved = mean >= {SOLVED:g}.  Best agent: the highest "
             f"agent mean and that agent's seed, with no interval — it is the sample "
             f"maximum (a bootstrap interval of it always ends at the observed best), and "
             f"`{source}` keeps no per-trial scores for an interval of that agent's own "
             f"mean.", ""]
    if discretization:
        lines += [f"Discretization: `{discretization}` ({_disc_summary(discretization)}).", ""]
    rnd = summary.get(("random", 0))
    platforms = [p for p in ("cpu", "vm") if any(k[0] == p for k in summary)]
    platforms += sorted({k[0] for k in summary} - set(platforms) - {"random"})
    for p in platforms:
        lines += [f"### {PLATFORM_NAMES.get(p, p)}", "",
                  "| updates | agents | success % | paper | best agent | paper | "
                  "top 50% | paper | all agents | paper | early stops |",
                  "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        keys = ([("random", 0)] if rnd else []) + sorted(k for k in summary if k[0] == p)
        for k in keys:
            m = summary[k]
            label = "0 (random)" if k[0] == "random" else f"{k[1]:,}"
            cells = [label, str(m["n"])]
            for metric in METRICS:
                cells += [_val(m, metric), _paper(p, metric, k[1]) if k[0] != "random"
                          else "—"]
            cells.append(str(m["early_stops"]))
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
        peak = max((k for k in summary if k[0] == p),
                   key=lambda k: (summary[k]["success"][0], -k[1]), default=None)
        if peak:
            m = summary[peak]
            lines += [f"Peak success rate {m['success'][0]:.0f}% at {peak[1]:,} updates; "
                      f"highest all-agent mean "
                      + "{:.2f} at {:,} updates.".format(
                          *max(((summary[k]["all"][0], k[1]) for k in summary
                                if k[0] == p), key=lambda t: (t[0], -t[1]))), ""]
    lines += _verdict_lines(summary)
    return "\n".join(lines)


def verdicts(summary: dict) -> list[dict]:
    """Every number of PAPER that our grid has a budget for, beside ours: platform,
    metric, budget, paper, ours, lo, hi (nan without an interval), verdict, and for a
    success rate the Fisher exact p of the two counts."""
    out = []
    for (platform, metric), values in PAPER.items():
        for budget, paper in values.items():
            m = summary.get((platform, budget))
            if m is None:
                continue
            approx = isinstance(paper, str)
            value = float(paper.lstrip("≈")) if approx else float(paper)
            ours, lo, hi = m[metric]
            if INTERVALS[metric] is None:
                verdict = "equal" if math.isclose(ours, value) else "differs"
            else:
                verdict = "inside" if lo <= value <= hi else "outside"
            row = {"platform": platform, "metric": metric, "budget": budget,
                   "paper": paper, "ours": ours, "lo": lo, "hi": hi, "verdict": verdict,
                   "p": math.nan}
            if metric == "success":
                row["p"] = fisher_exact(m["solved"], m["n"],
                                        round(value * PAPER_AGENTS / 100), PAPER_AGENTS)
            out.append(row)
    return out


def peaks(summary: dict) -> list[dict]:
    """Where each curve the paper names a peak of peaks in ours (the smallest budget of
    the highest value)."""
    out = []
    for (platform, metric), budget in PAPER_PEAKS.items():
        keys = [k for k in summary if k[0] == platform]
        if not keys:
            continue
        best = max(keys, key=lambda k: (summary[k][metric][0], -k[1]))
        out.append({"platform": platform, "metric": metric, "paper": budget,
                    "ours": best[1], "value": summary[best][metric][0]})
    return out


def _verdict_lines(summary: dict) -> list[str]:
    rows = verdicts(summary)
    if not rows:
        return []
    lines = ["### Every number the paper states", "",
             "Ours with its 95% interval, and whether the paper's value is inside it "
             "(best agent: equal or not; it has no interval).  Success rates: the "
             f"two-sided Fisher exact p of our count against the paper's (of "
             f"{PAPER_AGENTS} agents).", "",
             "| platform | metric | updates | paper | ours | 95% interval | verdict | "
             "Fisher p |", "|---|---|---:|---:|---:|---:|---|---:|"]
    for r in rows:
        fmt = "{:.0f}" if r["metric"] == "success" else "{:.2f}"
        paper = r["paper"] if isinstance(r["paper"], str) else fmt.format(r["paper"])
        interval = ("—" if math.isnan(r["lo"]) else
                    f"[{r['lo']:.0f}, {r['hi']:.0f}]" if r["metric"] == "success" else
                    f"[{r['lo']:.1f}, {r['hi']:.1f}]")
        p = "—" if math.isnan(r["p"]) else f"{r['p']:.3f}" if r["p"] >= 0.001 else "<0.001"
        lines.append(f"| {PLATFORM_NAMES.get(r['platform'], r['platform']).split(' ')[0]} "
                     f"| {TITLES[r['metric']].split(' (')[0]} | {r['budget']:,} | {paper} "
                     f"| {fmt.format(r['ours'])} | {interval} | {r['verdict']} | {p} |")
    inside = sum(r["verdict"] in ("inside", "equal") for r in rows)
    lines += ["", f"{inside} of {len(rows)} inside (or equal).", ""]
    pk = peaks(summary)
    if pk:
        lines += ["Where the curves peak (the smallest budget of the highest value):", "",
                  "| platform | metric | paper | ours |", "|---|---|---:|---:|"]
        for r in pk:
            fmt = "{:.0f}%" if r["metric"] == "success" else "{:.2f}"
            lines.append(f"| {PLATFORM_NAMES.get(r['platform'], r['platform']).split(' ')[0]}"
                         f" | {TITLES[r['metric']].split(' (')[0]} | {r['paper']:,} | "
                         f"{r['ours']:,} ({fmt.format(r['value'])}) |")
        lines.append("")
    return lines


def _disc_summary(name: str) -> str:
    from ucc.discretization import DISCRETIZATIONS
    d = DISCRETIZATIONS.get(name)
    return d.summary if d else "not a known discretization"


RECORD_BYTES = 1 << 20         # experiment.json's cap, as ucc experiment reads it


def experiment_discretization(folder: Path) -> str | None:
    """The discretization experiment.json names; ``tuned`` for one written before
    discretizations were named; None without a readable experiment.json (a regular file
    of at most RECORD_BYTES holding a JSON object whose discretization is a string)."""
    import json
    from ucc.files import read_regular
    try:
        record = json.loads(read_regular(folder / "experiment.json", RECORD_BYTES))
    except (OSError, ValueError, RecursionError):
        return None
    name = record.get("discretization", "tuned") if isinstance(record, dict) else None
    return name if isinstance(name, str) else None


def figure(summary: dict, path: Path, dpi: int = 100,
           discretization: str | None = None) -> None:
    """Fig. 5: rows success rate / best agent / top 50% / all agents; columns CPU, VM."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cols = [p for p in ("cpu", "vm")]
    fig, axes = plt.subplots(len(METRICS), 2, figsize=(9, 12), dpi=dpi, sharex=True,
                             squeeze=False)
    rnd = summary.get(("random", 0))
    for j, p in enumerate(cols):
        keys = sorted(k for k in summary if k[0] == p)
        if rnd:
            keys = [("random", 0)] + keys
        xs = np.array([k[1] for k in keys], dtype=float) / 1000.0
        for i, metric in enumerate(METRICS):
            ax = axes[i][j]
            if keys:
                v = np.array([summary[k][metric][0] for k in keys])
                if INTERVALS[metric] is not None:
                    lo = np.array([summary[k][metric][1] for k in keys])
                    hi = np.array([summary[k][metric][2] for k in keys])
                    ax.fill_between(xs, lo, hi, color="C0", alpha=0.25, linewidth=0,
                                    label="95% interval")
                ax.plot(xs, v, "o-", color="C0", ms=4, label="ours")
            pap = PAPER.get((p, metric), {})
            px = [b / 1000.0 for b, val in pap.items() if not isinstance(val, str)]
            py = [val for val in pap.values() if not isinstance(val, str)]
            approx = sorted(b / 1000.0 for b, val in pap.items() if isinstance(val, str))
            if approx:                                  # "near 30% from 60,000 onward"
                ax.plot(approx, [float(pap[int(b * 1000)].lstrip("≈")) for b in approx],
                        "--", color="C3", lw=1.2, label="paper: ≈")
            if px:
                ax.plot(px, py, "s", color="C3", ms=6, mfc="none", mew=1.5,
                        label="paper (text)")
            if metric == "success":
                ax.set_ylim(-2, 102)
            else:
                ax.axhline(SOLVED, color="0.5", ls=":", lw=1)
                ax.set_ylim(0, 210)
            ax.grid(alpha=0.3)
            ax.set_title(f"{PLATFORM_NAMES.get(p, p)}: {TITLES[metric]}", fontsize=10)
            if i == len(METRICS) - 1:
                ax.set_xlabel("weight updates (thousands); 0 = random policy")
            if j == 0:
                ax.set_ylabel("% solved" if metric == "success" else "mean score")
            if i == 0 and j == 0:
                ax.legend(fontsize=8, loc="upper left")
    fig.suptitle("Agent performance on CartPole-v0 (cf. the paper's Fig. 5)"
                 + (f"; discretization {discretization}" if discretization else ""),
                 fontsize=12)
    fig.tight_layout()
    from ucc.atomic import atomic_writer
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_writer(path) as f:
            fig.savefig(f, format="png")
    finally:
        plt.close(fig)


def compare(base: dict, summary: dict) -> list[dict]:
    """Per (platform, budget) that both summaries have: the success rates and all-agent
    means of ``base`` and ``summary``, their differences, the Fisher exact p of the two
    success counts, and a 95% bootstrap interval of the difference of the means (the
    two resamples of metrics(), each seeded from its key)."""
    out = []
    for key in sorted(set(base) & set(summary)):
        if key[0] == "random":
            continue
        a, b = base[key], summary[key]
        d_all = b["all"][0] - a["all"][0]
        diff = b["_boot_all"] - a["_boot_all"]
        out.append({"platform": key[0], "budget": key[1],
                    "base_success": a["success"][0], "success": b["success"][0],
                    "d_success": b["success"][0] - a["success"][0],
                    "p": fisher_exact(a["solved"], a["n"], b["solved"], b["n"]),
                    "base_all": a["all"][0], "all": b["all"][0], "d_all": d_all,
                    "d_all_lo": float(np.percentile(diff, 2.5)),
                    "d_all_hi": float(np.percentile(diff, 97.5))})
    return out


def compare_markdown(rows: list[dict], base_name: str, name: str) -> str:
    lines = [f"### Against `{base_name}`", "",
             f"`{name}` minus `{base_name}`: success rate (percentage points, two-sided "
             f"Fisher exact p of the two counts) and all-agent mean (95% bootstrap "
             f"interval of the difference).", "",
             "| platform | updates | success % | Δ | Fisher p | all agents | Δ [95%] |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        p = f"{r['p']:.3f}" if r["p"] >= 0.001 else "<0.001"
        lines.append(f"| {PLATFORM_NAMES.get(r['platform'], r['platform']).split(' ')[0]} "
                     f"| {r['budget']:,} | {r['base_success']:.0f} → {r['success']:.0f} | "
                     f"{r['d_success']:+.0f} | {p} | {r['base_all']:.2f} → {r['all']:.2f} "
                     f"| {r['d_all']:+.2f} [{r['d_all_lo']:+.1f}, {r['d_all_hi']:+.1f}] |")
    if not rows:
        lines.append("| — | no platform and budget in common | | | | | |")
    return "\n".join(lines) + "\n"


def report(folder: Path, md_path: Path | None = None, fig_path: Path | None = None,
           figures: bool = True, against: Path | None = None,
           dropped: list | None = None) -> str:
    """The report of ``folder``; rows that are not valid (repeated agents, garbage)
    raise ExperimentError, or with ``dropped`` a list are left out and listed there."""
    csv_path = folder / "agents.csv"
    if not csv_path.exists():
        raise ExperimentError(f"{folder}: no agents.csv (run `ucc experiment --out "
                              f"{folder}` first)")
    rows = read_rows(csv_path, dropped=dropped)
    if not rows:
        raise ExperimentError(f"{csv_path}: no finished agents yet")
    summary = summarise(rows)
    disc = experiment_discretization(folder)
    text = markdown(summary, discretization=disc)
    if against is not None:
        base_csv = against / "agents.csv"
        if not base_csv.exists():
            raise ExperimentError(f"--against {against}: no agents.csv")
        base = summarise(read_rows(base_csv))
        text += "\n" + compare_markdown(compare(base, summary), str(against), str(folder))
    from ucc.atomic import write_atomic
    write_atomic(md_path or folder / "report.md", text + "\n")
    if figures:
        figure(summary, fig_path or folder / "figures" / "fig5.png", discretization=disc)
    return text

"""The experiment grid and its resumable record, ``DIR/agents.csv``.

For each platform and budget, agents ``k = 0 .. agents-1`` are trained with seed
``S + k`` (``seeding="paired"``, the default: the same seeds for every budget, so an
agent that stopped early is the same agent at every larger budget) or ``S + i * agents
+ k`` for the i-th budget (``seeding="independent"``: every budget its own agents), and
judged greedily in gymnasium's ``CartPole-v0`` over ``trials`` episodes, seeded
``EVAL_SEED_BASE + S + k`` (the same start states for an agent index on every platform
and budget, with either seeding).  One row per agent is appended to ``agents.csv`` as soon as the
agent is judged (flush + fsync); an interrupted run is resumed by running the same
command again: rows already present are skipped, a half-written last line is dropped.
"""
from __future__ import annotations

import csv
import io
import json
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

PLATFORMS = ("vm", "cpu")
# the VM network of each discretization (ucc.discretization; programs/make_qlearn.py)
NETWORKS = {"paper": "programs/qlearn.yaml", "tuned": "programs/qlearn-tuned.yaml"}
EVAL_SEED_BASE = 1_000_000
SEEDINGS = ("paired", "independent")
# the CPU baseline's switches ``--cpu KEY=VALUE`` may set (ucc.baseline.qlearn.Config)
CPU_SWITCHES = {"div8": "bool", "clamp": "bool", "int_round": ("none", "nearest", "floor"),
                "fixed_cartpole": "bool", "lcg": "bool",
                "epsilon_score": ("running", "last"), "early_stop": "bool",
                "resets": ("gym", "chip")}
BOOLS = {"on": True, "true": True, "yes": True, "1": True,
         "off": False, "false": False, "no": False, "0": False}
FORMAT = "ucc-experiment/1"
COLUMNS = ["platform", "budget", "seed", "updates", "early_stop", "mean_score", "solved",
           "min_score", "max_score", "train_seconds", "eval_seed", "policy"]


class ExperimentError(ValueError):
    """Bad parameters or an unusable output folder (reported before any work)."""


def resolve_network(name: str) -> str:
    """A network path as given when it exists, else the built-in network of that name
    (``programs/qlearn.yaml``, ``qlearn``: ucc.builtin), as an absolute path."""
    from ucc.builtin import resolve
    from ucc.diag import DiagnosticError
    try:
        return str(Path(resolve(name)).resolve())
    except DiagnosticError as e:
        d = e.diagnostics[0]
        raise ExperimentError("; ".join([f"--network {d.message}", *d.notes])) from None


def parse_budgets(text: str) -> list[int]:
    """``START:STOP:STEP`` (inclusive of STOP) or a comma list ``10000,50000``."""
    text = text.strip()
    try:
        if ":" in text:
            parts = [int(p) for p in text.split(":")]
            if len(parts) != 3:
                raise ValueError
            start, stop, step = parts
            if step <= 0:
                raise ExperimentError(f"--budgets {text}: the step must be positive")
            out = list(range(start, stop + 1, step))
        else:
            out = [int(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise ExperimentError(f"--budgets {text!r}: expected START:STOP:STEP or a comma "
                              f"list of integers, e.g. 10000:100000:10000") from None
    if not out:
        raise ExperimentError(f"--budgets {text}: no budgets in this range")
    bad = [b for b in out if b <= 0]
    if bad:
        raise ExperimentError(f"--budgets {text}: a budget must be a positive number of "
                              f"updates, got {bad[0]}")
    if len(set(out)) != len(out):
        raise ExperimentError(f"--budgets {text}: a budget is repeated")
    return out


def parse_discretization(name: str) -> str:
    from ucc.discretization import NAMES
    if name not in NAMES:
        raise ExperimentError(f"--discretization {name}: unknown; choose from "
                              f"{', '.join(NAMES)}")
    return name


def network_discretization(path: str) -> str:
    """The discretization a network's ``policy`` section names (tuned when none)."""
    import yaml
    try:
        top = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as e:
        raise ExperimentError(f"--network {path}: unreadable ({e})") from None
    pol = top.get("policy") if isinstance(top, dict) else None
    return str((pol or {}).get("discretization", "tuned"))


def check_network(network: str, discretization: str) -> None:
    have = network_discretization(resolve_network(network))
    if have != discretization:
        raise ExperimentError(f"--network {network} discretizes '{have}', the experiment "
                              f"'{discretization}'; use {NETWORKS.get(discretization, '?')} "
                              f"or --discretization {have}")


def parse_cpu_switches(items) -> dict:
    """``KEY=VALUE`` items of ``--cpu`` as Config keyword arguments (only those that differ
    from the baseline's defaults are kept, so the record names what was switched)."""
    from ucc.baseline.qlearn import Config
    from ucc.diag import did_you_mean
    default = Config()
    out: dict = {}
    for item in items:
        key, eq, text = item.partition("=")
        key, text = key.strip().replace("-", "_"), text.strip().lower()
        if not eq or not key:
            raise ExperimentError(f"--cpu {item!r}: expected KEY=VALUE, e.g. "
                                  f"--cpu early_stop=off")
        kind = CPU_SWITCHES.get(key)
        if kind is None:
            hint = did_you_mean(key, CPU_SWITCHES)
            raise ExperimentError(f"--cpu {item}: unknown switch {key!r} (the switches: "
                                  f"{', '.join(CPU_SWITCHES)})" + (f"; {hint}" if hint else ""))
        if key in out:
            raise ExperimentError(f"--cpu {item}: {key} is set twice")
        if kind == "bool":
            if text not in BOOLS:
                raise ExperimentError(f"--cpu {item}: {key} is on or off")
            value = BOOLS[text]
        else:
            if text not in kind:
                raise ExperimentError(f"--cpu {item}: {key} is one of {', '.join(kind)}")
            value = None if text == "none" else text
        out[key] = value
    return {k: v for k, v in out.items() if getattr(default, k) != v}


def switch_text(value) -> str:
    """A CPU switch's value as ``--cpu`` spells it."""
    return {True: "on", False: "off", None: "none"}.get(value, str(value)) \
        if isinstance(value, (bool, type(None))) else str(value)


def parse_platforms(text: str) -> list[str]:
    out = [p.strip().lower() for p in text.split(",") if p.strip()]
    if not out:
        raise ExperimentError("--platform: name at least one of vm, cpu")
    for p in out:
        if p not in PLATFORMS:
            raise ExperimentError(f"--platform: unknown platform {p!r}; choose from "
                                  f"{', '.join(PLATFORMS)} (comma-separated)")
    if len(set(out)) != len(out):
        raise ExperimentError("--platform: a platform is repeated")
    return out


@dataclass
class Params:
    agents: int = 100
    budgets: list[int] = field(default_factory=lambda: list(range(10_000, 100_001, 10_000)))
    platforms: list[str] = field(default_factory=lambda: list(PLATFORMS))
    seed: int = 0
    trials: int = 100
    env: str = "CartPole-v0"
    network: str = "programs/qlearn.yaml"
    discretization: str = "paper"
    seeding: str = "paired"
    ties: str = "random"                 # greedy evaluation: ucc.baseline.evaluate.TIES
    cpu: dict = field(default_factory=dict)     # CPU baseline switches (Config fields)

    def seeds(self, budget: int) -> list[int]:
        """The training seeds of a budget's agents (k = 0 .. agents-1)."""
        first = self.seed
        if self.seeding == "independent":
            first += self.budgets.index(budget) * self.agents
        return list(range(first, first + self.agents))

    def to_json(self) -> dict:
        return {"format": FORMAT, **asdict(self), "eval_seed_base": EVAL_SEED_BASE}


# ------------------------------------------------------------------ the record
def read_rows(path: Path, repair: bool = False) -> list[dict]:
    """Rows of agents.csv.  A last line without its newline (a kill mid-write) or with
    the wrong number of fields is dropped; with ``repair`` it is cut from the file."""
    if not path.exists():
        return []
    data = path.read_bytes()
    keep = len(data)
    if data and not data.endswith(b"\n"):
        keep = data.rfind(b"\n") + 1
    text = data[:keep].decode("utf-8", errors="replace")
    lines = text.splitlines(keepends=True)
    rows = []
    if lines:
        reader = csv.reader(io.StringIO(text))
        header = next(reader, None)
        if header != COLUMNS:
            raise ExperimentError(f"{path}: not an agents.csv of this version (header "
                                  f"{header!r})")
        for rec in reader:
            if len(rec) != len(COLUMNS):
                continue
            try:
                rows.append(_typed(dict(zip(COLUMNS, rec))))
            except ValueError:
                continue
    if repair and keep != len(data):
        with open(path, "r+b") as f:
            f.truncate(keep)
            f.flush()
            os.fsync(f.fileno())
    return rows


def _typed(r: dict) -> dict:
    return {"platform": r["platform"], "budget": int(r["budget"]), "seed": int(r["seed"]),
            "updates": int(r["updates"]), "early_stop": r["early_stop"] == "True",
            "mean_score": float(r["mean_score"]), "solved": r["solved"] == "True",
            "min_score": int(r["min_score"]), "max_score": int(r["max_score"]),
            "train_seconds": float(r["train_seconds"]), "eval_seed": int(r["eval_seed"]),
            "policy": r["policy"]}


class Record:
    """Append-only agents.csv: one line per agent, flushed and fsynced."""

    def __init__(self, path: Path):
        self.path = path
        new = not path.exists() or path.stat().st_size == 0
        self.f = open(path, "a", newline="", encoding="utf-8")
        self.w = csv.writer(self.f, lineterminator="\n")
        if new:
            self.w.writerow(COLUMNS)
            self._sync()

    def _sync(self):
        self.f.flush()
        os.fsync(self.f.fileno())

    def append(self, row: dict) -> None:
        self.w.writerow([row[c] for c in COLUMNS])
        self._sync()

    def close(self):
        self.f.close()


# ------------------------------------------------------------------ preparing DIR
def prepare(out: Path, params: Params) -> list[dict]:
    """Check the folder and its experiment.json; return the rows already done."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ExperimentError(f"--out {out}: cannot create the folder ({e.strerror})") \
            from None
    if not out.is_dir():
        raise ExperimentError(f"--out {out}: not a folder")
    if not os.access(out, os.W_OK | os.X_OK):
        raise ExperimentError(f"--out {out}: the folder is not writable")
    meta_path = out / "experiment.json"
    want = params.to_json()
    csv_path = out / "agents.csv"
    if meta_path.exists():
        try:
            have = json.loads(meta_path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as e:
            raise ExperimentError(f"{meta_path}: unreadable ({e})") from None
        have.setdefault("discretization", "tuned")     # written before they were named
        for key, old in (("seeding", "paired"), ("ties", "random"), ("cpu", {})):
            have.setdefault(key, old)                  # written before these existed
        diff = sorted((k for k in want if have.get(k) != want[k]),
                      key=lambda k: k != "discretization")     # the cause, when it is
        if diff:
            k = diff[0]
            raise ExperimentError(
                f"--out {out} holds another experiment: its {k} is {have.get(k)!r}, this "
                f"run's is {want[k]!r} (experiment.json); resume it with the same "
                f"parameters or choose another --out")
    elif csv_path.exists() and csv_path.stat().st_size:
        raise ExperimentError(f"--out {out}: has an agents.csv but no experiment.json; "
                              f"choose another --out")
    else:
        from ucc.policyfile import write_json_atomic
        write_json_atomic(meta_path, want)
    rows = read_rows(csv_path, repair=True)
    return rows


# ------------------------------------------------------------------ tasks
@dataclass
class Task:
    platform: str
    budget: int
    seeds: list[int]             # contiguous
    out: str                     # DIR (absolute)
    trials: int
    env: str
    network: str
    threads: int = 1
    discretization: str = "paper"
    eval_seeds: list[int] = field(default_factory=list)    # one per seed
    ties: str = "random"
    cpu: dict = field(default_factory=dict)


def plan(params: Params, done: set, out: Path, vm_chunk: int = 20, cpu_chunk: int = 1,
         threads: int = 1) -> list[Task]:
    """Tasks for the agents not yet in agents.csv: contiguous runs of seeds, cut into
    chunks (VM: one compiled Simulation per chunk; CPU: one agent per task)."""
    tasks = []
    for platform in params.platforms:
        size = vm_chunk if platform == "vm" else cpu_chunk
        for budget in params.budgets:
            seeds = params.seeds(budget)
            eval_seed = {s: EVAL_SEED_BASE + params.seed + k for k, s in enumerate(seeds)}
            todo = [s for s in seeds if (platform, budget, s) not in done]
            runs, cur = [], []
            for s in todo:
                if cur and (s != cur[-1] + 1 or len(cur) >= size):
                    runs.append(cur)
                    cur = []
                cur.append(s)
            if cur:
                runs.append(cur)
            tasks += [Task(platform, budget, r, str(out.resolve()), params.trials,
                           params.env, resolve_network(params.network), threads,
                           params.discretization, [eval_seed[s] for s in r], params.ties,
                           params.cpu if platform == "cpu" else {}) for r in runs]
    # the random policy (an all-equal Q-table: every action a coin flip) at 0 updates,
    # judged with the same trials and evaluation seeds: the 0 of the learning curves
    todo = [params.seed + k for k in range(params.agents)
            if ("random", 0, params.seed + k) not in done]
    if todo:
        tasks.append(Task("random", 0, todo, str(out.resolve()), params.trials, params.env,
                          "", threads, params.discretization,
                          [EVAL_SEED_BASE + s for s in todo], "random"))   # a coin always
    # the longest tasks first keeps the pool busy to the end
    tasks.sort(key=lambda t: -t.budget * len(t.seeds))
    return tasks


def policy_relpath(platform: str, budget: int, seed: int) -> str:
    return f"policies/{platform}/{budget}/seed-{seed}.json"


def run_task(task: Task) -> list[dict]:
    """Train and judge the agents of one task (in a worker); write their policies and
    return their rows."""
    if task.threads > 0:
        os.environ["UCC_THREADS"] = str(task.threads)
    from ucc.baseline.evaluate import evaluate
    from ucc.policyfile import write
    out = Path(task.out)
    folder = out / "policies" / task.platform / str(task.budget)
    folder.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    if task.platform == "random":
        policies = [random_policy(s, task.discretization) for s in task.seeds]
    elif task.platform == "vm":
        policies = _train_vm(task)
    else:
        policies = _train_cpu(task)
    per_agent = (time.perf_counter() - t0) / len(task.seeds)
    rows = []
    eval_seeds = dict(zip(task.seeds, task.eval_seeds or
                          [EVAL_SEED_BASE + s for s in task.seeds]))
    for pol in policies:
        seed = int(pol.meta["seed"])
        rel = policy_relpath(task.platform, task.budget, seed)
        write(out / rel, pol)
        ev = evaluate(pol, trials=task.trials, seed=eval_seeds[seed], env_id=task.env,
                      ties=task.ties)
        rows.append({"platform": task.platform, "budget": task.budget, "seed": seed,
                     "updates": int(pol.meta["updates"]),
                     "early_stop": bool(pol.meta["early_stop"]),
                     "mean_score": round(ev.mean, 4), "solved": bool(ev.solved),
                     "min_score": int(min(ev.scores)), "max_score": int(max(ev.scores)),
                     "train_seconds": round(per_agent, 3),
                     "eval_seed": eval_seeds[seed], "policy": rel})
    return rows


def random_policy(seed: int, discretization: str = "paper"):
    """All-equal Q-values: greedy play breaks every tie at random (a uniform policy)."""
    from ucc.policyfile import N_STATES, Policy
    from ucc.discretization import get
    return Policy(edges=get(discretization).edges, discretization=discretization,
                  q=[[0] * N_STATES, [0] * N_STATES],
                  meta={"platform": "random", "seed": seed, "updates": 0, "budget": 0,
                        "early_stop": False})


def _train_vm(task: Task):
    from vm.loader import load_network
    from vm.sim import Simulation
    from vm.policy import export_policies
    net = load_network(task.network)
    sim = Simulation(net, agents=len(task.seeds), seed=task.seeds[0], engine="auto")
    sim.run(task.budget * net.gating.period)
    meta = {"platform": "vm", "network": task.network, "engine": sim.engine.name,
            "turns_requested": task.budget, "budget": task.budget}
    return export_policies(sim, net, meta)


def _train_cpu(task: Task):
    from ucc.baseline.qlearn import Config, train
    out = []
    for s in task.seeds:
        out.append(train(Config(updates=task.budget, discretization=task.discretization,
                                **task.cpu), s).policy())
    return out

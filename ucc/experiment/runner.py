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
import hashlib
import io
import json
import os
import socket
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ucc.baseline import qlearn

PLATFORMS = ("vm", "cpu")
# the VM network of each discretization (ucc.discretization; programs/make_qlearn.py)
NETWORKS = {"paper": "programs/qlearn.yaml", "tuned": "programs/qlearn-tuned.yaml",
            "narrow": "programs/qlearn-plus.yaml"}
EVAL_SEED_BASE = 1_000_000
SEEDINGS = ("paired", "independent")
MAX_BUDGETS = 1000           # budgets in one grid
MAX_BUDGET = 10 ** 9         # weight updates of one agent
MAX_AGENTS = 1_000_000       # agents per platform and budget
MAX_WORKERS_PER_CORE = 4
# the CPU baseline's switches ``--cpu KEY=VALUE`` may set (ucc.baseline.qlearn.Config),
# with the values qlearn accepts
CPU_SWITCHES = {"div8": "bool", "clamp": "bool", "int_round": ("none",) + qlearn.INT_ROUNDS,
                "fixed_cartpole": "bool", "lcg": "bool",
                "epsilon_score": qlearn.EPSILON_SCORES, "early_stop": "bool",
                "resets": qlearn.RESETS}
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
            span = range(start, stop + 1, step)
            if len(span) > MAX_BUDGETS:
                raise ExperimentError(f"--budgets {text}: {len(span):,} budgets; a grid "
                                      f"has at most {MAX_BUDGETS:,}")
            out = list(span)
        else:
            if len(text) > 20 * MAX_BUDGETS:
                raise ExperimentError(f"--budgets: a list of at most {MAX_BUDGETS:,} budgets")
            out = [int(p) for p in text.split(",") if p.strip()]
    except ExperimentError:
        raise
    except ValueError:
        raise ExperimentError(f"--budgets {text!r}: expected START:STOP:STEP or a comma "
                              f"list of integers, e.g. 10000:100000:10000") from None
    if not out:
        raise ExperimentError(f"--budgets {text}: no budgets in this range")
    bad = [b for b in out if b <= 0]
    if bad:
        raise ExperimentError(f"--budgets {text}: a budget must be a positive number of "
                              f"updates, got {bad[0]}")
    huge = [b for b in out if b > MAX_BUDGET]
    if huge:
        raise ExperimentError(f"--budgets {text}: {huge[0]:,} updates; a budget is at most "
                              f"{MAX_BUDGET:,}")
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

    from vm.loader import MAX_NETWORK_BYTES
    text = read_input(Path(path), "network", MAX_NETWORK_BYTES).decode("utf-8", "replace")
    try:
        top = yaml.safe_load(text)
    except (yaml.YAMLError, RecursionError) as e:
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
    from ucc.diag import did_you_mean
    default = qlearn.Config()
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
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "on" if value else "off"
    return str(value)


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
def read_rows(path: Path, repair: bool = False, dropped: list | None = None) -> list[dict]:
    """Rows of agents.csv.  A last line without its newline (a kill mid-write) is
    dropped; with ``repair`` it is cut from the file.  Any other line that is not a
    valid row (a wrong field count, a value that does not parse or is out of range, an
    agent already seen) raises ExperimentError naming its line, or, when ``dropped`` is
    a list, is left out and described there as ``(line, reason)``."""
    if not path.exists():
        return []
    data = read_input(path, "agents.csv", MAX_RECORD_BYTES)
    keep = len(data)
    if data and not data.endswith(b"\n"):
        keep = data.rfind(b"\n") + 1
    text = data[:keep].decode("utf-8", errors="replace")
    rows = []
    if text:
        reader = csv.reader(io.StringIO(text))
        try:
            header = next(reader, None)
        except csv.Error as e:                 # a bare CR, a field of over 128 KiB
            header = f"that does not parse: {e}"
        if header != COLUMNS:
            raise ExperimentError(f"{path}: not an agents.csv of this version (header "
                                  f"{header!r:.300})")
        seen: dict = {}
        while True:
            try:
                rec = next(reader)
            except StopIteration:
                break
            except csv.Error as e:             # the reader goes on at the next line
                rec = e
            line = reader.line_num
            try:
                if isinstance(rec, csv.Error):
                    raise ValueError(f"not CSV ({rec})")
                if len(rec) != len(COLUMNS):
                    raise ValueError(f"{len(rec)} fields, not {len(COLUMNS)}")
                row = _typed(dict(zip(COLUMNS, rec)))
                key = (row["platform"], row["budget"], row["seed"])
                if key in seen:
                    raise ValueError(f"agent {key[0]} {key[1]} seed {key[2]} again (first "
                                     f"on line {seen[key]})")
            except ValueError as e:
                if dropped is None:
                    raise ExperimentError(f"{path}:{line}: not a row of an agent: {e}") \
                        from None
                dropped.append((line, str(e)))
                continue
            seen[key] = line
            rows.append(row)
    if repair and keep != len(data):
        with open(path, "r+b") as f:
            f.truncate(keep)
            f.flush()
            os.fsync(f.fileno())
    return rows


MAX_RECORD_BYTES = 1 << 30
MAX_SCORE = 100_000           # a mean score above any episode cap ucc judges with


def read_input(path: Path, what: str, cap: int) -> bytes:
    """The bytes of a regular file of at most ``cap`` bytes (ucc.files)."""
    from ucc.files import FileTooLarge, read_regular
    try:
        return read_regular(path, cap)
    except FileTooLarge:
        raise ExperimentError(f"{path}: the {what} is larger than {cap:,} bytes") from None
    except OSError as e:
        raise ExperimentError(f"{path}: cannot read the {what} ({e.strerror or e})") \
            from None


def _integer(text: str, lo: int, hi: int) -> int:
    if len(text) > 20:
        raise ValueError(f"{text[:20]}...: not an integer of at most 20 digits")
    v = int(text)
    if not lo <= v <= hi:
        raise ValueError(f"{v} outside {lo:,} .. {hi:,}")
    return v


def _real(text: str, lo: float, hi: float) -> float:
    v = float(text)
    if not (lo <= v <= hi):                        # also refuses nan
        raise ValueError(f"{text} outside {lo:g} .. {hi:g}")
    return v


def _flag(text: str) -> bool:
    if text not in ("True", "False"):
        raise ValueError(f"{text!r}: not True or False")
    return text == "True"


def _typed(r: dict) -> dict:
    if r["platform"] not in PLATFORMS + ("random",):
        raise ValueError(f"unknown platform {r['platform']!r}")
    big = 2 ** 63 - 1
    return {"platform": r["platform"], "budget": _integer(r["budget"], 0, MAX_BUDGET),
            "seed": _integer(r["seed"], 0, big),
            "updates": _integer(r["updates"], 0, MAX_BUDGET),
            "early_stop": _flag(r["early_stop"]),
            "mean_score": _real(r["mean_score"], 0, MAX_SCORE), "solved": _flag(r["solved"]),
            "min_score": _integer(r["min_score"], 0, MAX_SCORE),
            "max_score": _integer(r["max_score"], 0, MAX_SCORE),
            "train_seconds": _real(r["train_seconds"], 0, 1e9),
            "eval_seed": _integer(r["eval_seed"], 0, big), "policy": r["policy"]}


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


# ------------------------------------------------------------------ the network's identity
def _program_digest(obj) -> str:
    """sha256 of what a program is to the VM: its name, profile, words, registers and
    ports (so an edited include or another compiler's encoding is a change too)."""
    body = [obj.name, obj.profile, obj.words, [asdict(r) for r in obj.registers],
            [asdict(q) for q in obj.inputs], [asdict(q) for q in obj.outputs]]
    return hashlib.sha256(json.dumps(body, sort_keys=True, default=str)
                          .encode("utf-8")).hexdigest()


def network_fingerprint(network: str) -> dict:
    """The network file's sha256 and each population's program digest; loading the
    network also checks it (its diagnostics are raised before any folder is made)."""
    from ucc.cache import array_digest
    from vm.loader import load_network
    path = resolve_network(network)
    net = load_network(path)
    return {"file": hashlib.sha256(Path(path).read_bytes()).hexdigest(),
            "programs": {name: {"program": Path(pop.program.path).name,
                                "sha256": _program_digest(pop.program.obj)}
                         for name, pop in net.populations.items()},
            # the synapses themselves: .npy tables beside the file change them too
            "connections": {c.name: array_digest(c.mask, c.weights).hex()
                            for c in net.connections}}


def _fingerprint_shape(f) -> bool:
    """Whether ``f`` has the shape network_fingerprint gives (a hand-edited record may
    not)."""
    if not isinstance(f, dict) or not isinstance(f.get("file", ""), str):
        return False
    for key in ("programs", "connections"):
        part = f.get(key, {})
        if not isinstance(part, dict):
            return False
        if key == "programs" and not all(isinstance(v, dict) for v in part.values()):
            return False
    return True


def fingerprint_change(have: dict, want: dict) -> str | None:
    """What differs between two fingerprints, in words; None when nothing does."""
    if "connections" not in have:        # recorded before the synapses were fingerprinted
        want = {k: v for k, v in want.items() if k != "connections"}
    if have == want:
        return None
    hp, wp = have.get("programs", {}), want.get("programs", {})
    for name in sorted(set(hp) | set(wp)):
        if name not in wp:
            return f"population {name} is gone"
        if name not in hp:
            return f"population {name} is new"
        if hp[name] != wp[name]:
            return (f"population {name}'s program {wp[name].get('program')} has changed "
                    f"(another source, include or compiler)")
    hc, wc = have.get("connections", {}), want.get("connections", {})
    for name in sorted(set(hc) & set(wc)):
        if hc[name] != wc[name]:
            return f"connection {name}'s synapses have changed"
    return "the network file has changed"


# ------------------------------------------------------------------ one writer per DIR
class FolderLock:
    """An exclusive lock on DIR/.lock while a run writes DIR: ``flock``, so the kernel
    drops it when the holder dies (a killed run's lock is taken over at once).  The
    file names the holder (pid, host, start) for the message of a second run."""

    def __init__(self, out: Path):
        import fcntl
        self.path = out / ".lock"
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.read(self.fd, 4096).decode("utf-8", "replace")
            os.close(self.fd)
            try:
                h = json.loads(holder)
                who = (f"pid {h['pid']} on {h['host']}, started "
                       f"{time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(h['started']))}")
            except (ValueError, KeyError, TypeError):
                who = "another process"
            raise ExperimentError(f"--out {out} is being written by another ucc experiment "
                                  f"({who}); wait for it to end or choose another --out") \
                from None
        os.ftruncate(self.fd, 0)
        os.write(self.fd, json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                                      "started": time.time()}).encode("utf-8"))

    def release(self) -> None:
        if self.fd is not None:
            os.ftruncate(self.fd, 0)
            os.close(self.fd)                          # closing drops the flock
            self.fd = None


# ------------------------------------------------------------------ preparing DIR
def prepare(out: Path, params: Params, fingerprint: dict | None = None
            ) -> tuple[list[dict], FolderLock]:
    """Make and lock the folder, check its experiment.json (and, when both have one, the
    network's fingerprint); return the rows already done and the held lock."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ExperimentError(f"--out {out}: cannot create the folder ({e.strerror})") \
            from None
    if not out.is_dir():
        raise ExperimentError(f"--out {out}: not a folder")
    if not os.access(out, os.W_OK | os.X_OK):
        raise ExperimentError(f"--out {out}: the folder is not writable")
    lock = FolderLock(out)
    try:
        rows = _check_record(out, params, fingerprint)
    except BaseException:
        lock.release()
        raise
    return rows, lock


def _check_record(out: Path, params: Params, fingerprint: dict | None) -> list[dict]:
    meta_path = out / "experiment.json"
    want = params.to_json()
    want_default = Params().to_json()
    csv_path = out / "agents.csv"
    if meta_path.exists():
        try:
            have = json.loads(read_input(meta_path, "experiment record", 1 << 20)
                              .decode("utf-8"))
        except (OSError, ValueError, RecursionError) as e:   # ValueError: not UTF-8, not
            from ucc.diag import python_error_text
            raise ExperimentError(f"{meta_path}: unreadable "  # JSON, 4,300+ digits
                                  f"({python_error_text(e)})") from None
        if not isinstance(have, dict):
            raise ExperimentError(f"{meta_path}: not an experiment record (a JSON object "
                                  f"with format {FORMAT!r})")
        have.setdefault("discretization", "tuned")     # written before they were named
        for key in ("seeding", "ties", "cpu"):         # written before these existed:
            have.setdefault(key, want_default[key])    # their defaults
        diff = sorted((k for k in want if have.get(k) != want[k]),
                      key=lambda k: k != "discretization")     # the cause, when it is
        if diff:
            k = diff[0]
            raise ExperimentError(
                f"--out {out} holds another experiment: its {k} is {have.get(k)!r}, this "
                f"run's is {want[k]!r} (experiment.json); resume it with the same "
                f"parameters or choose another --out")
        recorded = have.get("network_hash")
        if recorded is not None and not _fingerprint_shape(recorded):
            raise ExperimentError(f"--out {out}: experiment.json's network_hash is "
                                  f"unreadable (expected the mapping ucc experiment "
                                  f"writes); choose another --out")
        if recorded and fingerprint:
            change = fingerprint_change(recorded, fingerprint)
            if change:
                raise ExperimentError(
                    f"--out {out} was trained with another {params.network}: {change} "
                    f"since the run began (experiment.json's network_hash); its rows "
                    f"and new ones would mix two networks: choose another --out")
    elif csv_path.exists() and csv_path.stat().st_size:
        raise ExperimentError(f"--out {out}: has an agents.csv but no experiment.json; "
                              f"choose another --out")
    else:
        from ucc.policyfile import write_json_atomic
        write_json_atomic(meta_path, {**want, **({"network_hash": fingerprint}
                                                 if fingerprint else {})})
    return read_rows(csv_path, repair=True)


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

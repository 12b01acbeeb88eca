"""One agent: is the lanes engine within 10% of the compiled engine, or faster, on every
network in programs/?  Measured side by side in one run and printed as ratios.

    python -m benchmarks.one_agent             # 5 rounds, 3-4 minutes on 2 busy cores
    python -m benchmarks.one_agent --quick     # 3 rounds, shorter runs (1-2 minutes)
    python -m benchmarks.one_agent --only qlearn-infer --policy-in-process

``engine=auto`` picks the compiled engine (generated C, one agent at a time) only for
one agent of a network without learning and without probes; lanes (generated C++, agents
in SIMD lanes) everywhere else.  If lanes is within 10% of compiled, or faster, on every
``programs/*.yaml`` at one agent, compiled can go.  Every network (sorted glob) is
measured two ways, each engine forced (``--engine compiled`` / ``--engine lanes``):

(a) the whole process as a user sees it: ``ucc run NET --agents 1 --engine E`` (the
    ``ucc`` console script next to ``sys.executable``), timed from outside, start-up
    included.  The run length is the network's own ('steps' in the file); where that run
    is very short (under ``--short-steps`` steps: the process is then mostly start-up) a
    long run is measured as well: the steps the compiled engine needs for about
    ``--long-seconds`` in-process (from the calibration run: best of three; at most
    ``--long-max``), in whole turns of the gating ring (``--updates``) where there is one.
    An inference network (its 'policy' section names a 'score' and no learning 'rate')
    is run with ``--policy P``, P made first by
    ``ucc run programs/qlearn.yaml --updates 2000 --save-policy P``; so is a network
    whose failed run asks for ``--policy`` in its error message; one that still fails
    (e.g. it cannot run at one agent) is printed with the reason and skipped.
(b) the engine alone, in-process: ``Simulation(load_network(NET), agents=1, engine=E)``,
    one warm-up ``run(period)`` (the State's first touch), then ``run(steps)`` timed, for a
    fixed number of steps per network: about ``--b-seconds`` for one compiled plus one
    lanes run, from a calibration run, in whole turns; a training network (policy 'rate':
    its ring halts when the score reaches 500, after which steps are nearly free) at most
    ``--max-updates`` turns.  The network is run as its file has it, probes included (the
    compiled engine then steps from Python, one call per step, as ``ucc run`` does); for a
    network with probes, the same without them is printed too ("(b) no probes"), the
    engine's own speed.  A network that needs host-side set-up (an inference network:
    its policy loaded) is skipped in (b) unless ``--policy-in-process`` (which loads it
    with vm.policy.load_policy, as ``ucc run --policy`` does).

The engines' build caches are warmed first (one untimed ``ucc run`` per engine and
network, and the calibration runs in this process), so no compile time is measured.
The machine is shared and noisy, so the engines alternate: each of ``--rounds`` rounds
runs, per network and measurement, compiled, lanes, lanes, compiled (ABBA); a round's
ratio is lanes' two times over compiled's two (time ratio: above 1 lanes is slower), and
a row's ratio is the median of the rounds' ratios, printed with their range and the
engines' median seconds.  The verdict reads the median: "lanes within 10%" (0.90-1.10),
"lanes faster" (below 0.90), "lanes slower by X%" (above 1.10); rounds above 1.10 are
counted beside a median that is not.  Not a timed test; numbers depend on the machine and
its load (printed at the start and the end).
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vm import Simulation, load_network

ABBA = ("compiled", "lanes", "lanes", "compiled")
WITHIN = 0.10


def ucc_command() -> list[str]:
    """The ``ucc`` console script of this interpreter's environment."""
    here = Path(sys.executable).parent / "ucc"
    if here.exists():
        return [str(here)]
    found = shutil.which("ucc")
    if found:
        return [found]
    raise SystemExit("no `ucc` console script next to sys.executable or on PATH "
                     "(pip install -e . in the venv)")


def median(xs: list[float]) -> float:
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else (xs[n // 2 - 1] + xs[n // 2]) / 2


def load() -> str:
    a, b, c = os.getloadavg()
    return f"load average {a:.2f} {b:.2f} {c:.2f} (1, 5, 15 min)"


def error_line(r: subprocess.CompletedProcess) -> str:
    """The first diagnostic line of a failed ``ucc`` run (else its last line)."""
    lines = [x.strip() for x in (r.stderr + r.stdout).splitlines() if x.strip()]
    for x in lines:
        if x.startswith("error") or "Error" in x:
            return x
    return lines[-1] if lines else f"exit status {r.returncode}"


def run_cli(cmd: list[str]) -> tuple[float, subprocess.CompletedProcess]:
    t = time.perf_counter()
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=False)
    return time.perf_counter() - t, r


def whole_steps(n: float, period: int) -> int:
    return max(1, round(n / period)) * period


@dataclasses.dataclass
class Case:
    path: Path
    net: object
    period: int
    extra: list[str] = dataclasses.field(default_factory=list)   # e.g. --policy P
    notes: list[str] = dataclasses.field(default_factory=list)
    auto: str = "?"
    per_step: dict = dataclasses.field(default_factory=dict)     # engine -> s/step
    a_runs: list = dataclasses.field(default_factory=list)       # (label, steps, args)
    per_step_np: dict = dataclasses.field(default_factory=dict)  # the same, no probes
    b_steps: int = 0
    b_steps_np: int = 0
    b_policy: str | None = None
    skip_b: str = ""

    @property
    def name(self) -> str:
        return self.path.name

    @property
    def inference(self) -> bool:
        p = self.net.policy or {}
        return "score" in p and "rate" not in p

    @property
    def training(self) -> bool:
        return "rate" in (self.net.policy or {})

    def length_args(self, steps: int) -> list[str]:
        if self.net.gating is not None:
            return ["--updates", str(steps // self.period)]
        return ["--steps", str(steps)]


def make_policy(ucc: list[str], tmp: Path) -> tuple[str | None, str]:
    p = tmp / "p.json"
    cmd = ucc + ["run", str(ROOT / "programs" / "qlearn.yaml"), "--updates", "2000",
                 "--save-policy", str(p)]
    _, r = run_cli(cmd)
    shown = f"ucc run programs/qlearn.yaml --updates 2000 --save-policy {p}"
    if r.returncode != 0 or not p.exists():
        return None, f"{shown} failed: {error_line(r)}"
    return str(p), shown


def prepare_cli(case: Case, ucc: list[str], policy) -> str:
    """One untimed ``ucc run`` per engine (warms the build caches); sets case.extra.
    Returns why the network is skipped, or ''."""
    if case.inference:
        if policy() is None:
            return "needs --policy and the policy could not be made"
        case.extra = ["--policy", policy()]
        case.notes.append("inference network: (a) runs with --policy <tmp>/p.json")
    outs = {}
    for e in ("compiled", "lanes"):
        cmd = ucc + ["run", str(case.path), "--agents", "1", "--engine", e] + case.extra
        _, r = run_cli(cmd)
        if (r.returncode != 0 and "--policy" in error_line(r) and not case.extra
                and policy() is not None):
            case.extra = ["--policy", policy()]
            case.notes.append(f"asked for a policy ({error_line(r)}): runs with "
                              f"--policy <tmp>/p.json")
            cmd += case.extra
            _, r = run_cli(cmd)
        if r.returncode != 0:
            return f"`ucc run --agents 1 --engine {e}` fails: {error_line(r)}"
        if f"({e} engine)" not in r.stdout:
            return f"`--engine {e}` did not report running on the {e} engine"
        outs[e] = [x for x in r.stdout.splitlines() if not x.startswith("ran ")]
    if outs["compiled"] != outs["lanes"]:
        case.notes.append("WARNING: the engines' `ucc run` outputs differ (beyond the "
                          "timing line)")
    return ""


def new_sim(case: Case, engine: str, probes: bool = True):
    net = case.net if probes else dataclasses.replace(case.net, probes=[])
    sim = Simulation(net, agents=1, engine=engine)
    if case.b_policy is not None:
        from vm.policy import load_policy
        load_policy(sim, net, case.b_policy)
    return sim


def engine_time(case: Case, engine: str, steps: int, probes: bool = True) -> float:
    sim = new_sim(case, engine, probes)
    sim.run(case.period)                       # warm-up: the State's first touch
    t = time.perf_counter()
    sim.run(steps)
    return time.perf_counter() - t


def calibrate(case: Case) -> None:
    """Seconds per step of each engine (a short in-process run, after building both),
    with the network's probes and, if it has any, without."""
    k = whole_steps(max(1000, 1000 * case.period), case.period)
    for e in ("compiled", "lanes"):
        engine_time(case, e, case.period)      # build / load the engine once
        case.per_step[e] = min(engine_time(case, e, k) for _ in range(3)) / k
        if case.net.probes:
            engine_time(case, e, case.period, probes=False)
            case.per_step_np[e] = min(engine_time(case, e, 10 * k, probes=False)
                                      for _ in range(3)) / (10 * k)


def verdict(ratio: float) -> str:
    if ratio < 1 - WITHIN:
        return f"lanes faster ({(1 - ratio) * 100:.0f}% less time)"
    if ratio <= 1 + WITHIN:
        return "lanes within 10%"
    return f"lanes slower by {(ratio - 1) * 100:.0f}%"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=None,
                    help="ABBA rounds (default 5; 3 with --quick)")
    ap.add_argument("--quick", action="store_true",
                    help="3 rounds and shorter runs (--long-seconds 0.2, --b-seconds 0.15)")
    ap.add_argument("--only", default="",
                    help="comma-separated substrings: only networks whose file name has one")
    ap.add_argument("--short-steps", type=int, default=250_000,
                    help="(a) also measures a long run where the file's run has fewer "
                         "steps than this")
    ap.add_argument("--long-seconds", type=float, default=None,
                    help="(a) long run: about this many in-process seconds of the compiled "
                         "engine (default 0.4)")
    ap.add_argument("--long-max", type=int, default=1_000_000,
                    help="(a) long run: at most this many steps")
    ap.add_argument("--b-seconds", type=float, default=None,
                    help="(b) steps for about this many seconds of one compiled plus one "
                         "lanes run (default 0.3)")
    ap.add_argument("--b-max-steps", type=int, default=5_000_000,
                    help="(b) at most this many steps (an idle network costs ~20 ns a step)")
    ap.add_argument("--max-updates", type=int, default=25_000,
                    help="(b) at most this many turns for a training network (qlearn's "
                         "ring halts at a score of 500: seed 1 after 33,885 turns in "
                         "qlearn-exact.yaml)")
    ap.add_argument("--policy-in-process", action="store_true",
                    help="(b) also for inference networks, with the policy loaded by "
                         "vm.policy.load_policy (by default they are skipped in (b))")
    args = ap.parse_args(argv)
    rounds = max(1, args.rounds if args.rounds is not None else (3 if args.quick else 5))
    long_s = args.long_seconds if args.long_seconds is not None else \
        (0.2 if args.quick else 0.4)
    b_s = args.b_seconds if args.b_seconds is not None else (0.15 if args.quick else 0.3)

    ucc = ucc_command()
    t_start = time.perf_counter()
    print(f"machine: {os.cpu_count()} cores; {load()} at the start")
    print(f"ucc: {ucc[0]}; python {sys.version.split()[0]}; {rounds} ABBA rounds")
    paths = sorted((ROOT / "programs").glob("*.yaml"))
    if args.only:
        keys = [k for k in args.only.split(",") if k]
        paths = [p for p in paths if any(k in p.name for k in keys)]
    tmp = Path(tempfile.mkdtemp(prefix="ucc-one-agent-"))
    made: dict[str, str | None] = {}

    def policy():
        if "p" not in made:
            made["p"], how = make_policy(ucc, tmp)
            print(f"policy for inference networks: {how}")
        return made["p"]

    cases: list[Case] = []
    skipped: list[tuple[str, str]] = []
    print("warming the build caches (one untimed `ucc run` per engine and network, and "
          "in-process builds); calibrating run lengths ...", flush=True)
    for path in paths:
        try:
            net = load_network(path)
        except Exception as e:                 # noqa: BLE001 - report and go on
            skipped.append((path.name, f"does not load: {e}"))
            continue
        case = Case(path, net, net.gating.period if net.gating else 1)
        why = prepare_cli(case, ucc, policy)
        if why:
            skipped.append((path.name, why))
            continue
        try:
            case.auto = Simulation(net, agents=1, engine="auto").engine.name
            calibrate(case)
        except Exception as e:                 # noqa: BLE001
            skipped.append((path.name, f"in-process run fails: {type(e).__name__}: {e}"))
            continue
        c, la = case.per_step["compiled"], case.per_step["lanes"]
        # (a): the network's own run, and a long one if that is very short
        case.a_runs.append(("(a) ucc run, file's steps", net.steps, []))
        if net.steps < args.short_steps:
            n = whole_steps(min(args.long_max, long_s / c), case.period)
            if n > net.steps:
                case.a_runs.append(("(a) ucc run, long", n, case.length_args(n)))
        # (b)
        def b_length(c, la, case=case):
            n = min(args.b_max_steps, b_s / max(c + la, 1e-12))
            if case.training:
                n = min(n, args.max_updates * case.period)
            return whole_steps(n, case.period)
        case.b_steps = b_length(c, la)
        if case.net.probes:
            case.b_steps_np = b_length(case.per_step_np["compiled"],
                                       case.per_step_np["lanes"])
        if case.inference:
            if args.policy_in_process and made.get("p"):
                case.b_policy = made["p"]
                case.notes.append("(b) with the policy loaded by vm.policy.load_policy "
                                  "(--policy-in-process)")
            else:
                case.skip_b = ("(b) skipped: needs host-side set-up (its policy loaded; "
                               "--policy-in-process does it)")
        cases.append(case)

    # results[(case, label)] = {"compiled": [per-round sums], "lanes": [...]}
    results: dict[tuple[str, str], dict[str, list[float]]] = {}

    def measure(key, fn):
        got = {"compiled": 0.0, "lanes": 0.0}
        for e in ABBA:
            got[e] += fn(e)
        slot = results.setdefault(key, {"compiled": [], "lanes": []})
        for e, t in got.items():
            slot[e].append(t / 2)

    for rnd in range(rounds):
        print(f"round {rnd + 1}/{rounds} ({load()})", file=sys.stderr, flush=True)
        for case in cases:
            for label, steps, length in case.a_runs:
                def cli(e, length=length, case=case):
                    cmd = ucc + ["run", str(case.path), "--agents", "1", "--engine", e] \
                        + length + case.extra
                    dt, r = run_cli(cmd)
                    if r.returncode != 0:
                        raise SystemExit(f"{' '.join(cmd)} failed:\n{r.stdout}{r.stderr}")
                    return dt
                measure((case.name, label), cli)
            if not case.skip_b:
                measure((case.name, "(b) Simulation.run"),
                        lambda e, case=case: engine_time(case, e, case.b_steps))
                if case.net.probes:
                    measure((case.name, "(b) no probes"),
                            lambda e, case=case: engine_time(case, e, case.b_steps_np,
                                                             probes=False))

    # ---------------------------------------------------------------- report
    print()
    head = (f"{'network':<20}{'measurement':<28}{'steps':>11}{'compiled':>11}{'lanes':>10}"
            f"{'lanes/compiled':>16}  {'(rounds)':<13}  verdict")
    print(head)
    print("-" * len(head))
    fails: dict[str, list[str]] = {"a": [], "b": []}
    counted: dict[str, int] = {"a": 0, "b": 0}
    for case in cases:
        first = True
        rows = [(lab, st) for lab, st, _ in case.a_runs]
        if not case.skip_b:
            rows.append(("(b) Simulation.run", case.b_steps))
            if case.net.probes:
                rows.append(("(b) no probes", case.b_steps_np))
        for label, steps in rows:
            slot = results[(case.name, label)]
            q = [la / c for la, c in zip(slot["lanes"], slot["compiled"])]
            ratio = median(q)
            v = verdict(ratio)
            over = sum(x > 1 + WITHIN for x in q)
            if ratio <= 1 + WITHIN and over:
                v += f" ({over} of {len(q)} rounds above 1.10)"
            if max(median(slot["compiled"]), median(slot["lanes"])) < 0.005:
                v += " (under 5 ms: too short to read)"
            kind = label[1]
            if "no probes" not in label:
                counted[kind] += 1
                if ratio > 1 + WITHIN:
                    fails[kind].append(f"{case.name} {label[4:]} {ratio:.2f}x")
            print(f"{case.name if first else '':<20}{label:<28}{steps:>11,}"
                  f"{median(slot['compiled']):>10.3f}s{median(slot['lanes']):>9.3f}s"
                  f"{ratio:>15.2f}x  ({min(q):.2f}-{max(q):.2f}){'':<2}  {v}")
            first = False
        info = [f"auto picks {case.auto} at 1 agent",
                "learns" if any(c.plastic for c in case.net.connections) else "no learning",
                f"probes {', '.join(p.key for p in case.net.probes)}" if case.net.probes
                else "no probes",
                (f"calibration {case.per_step['compiled'] * 1e6:.2f} / "
                 f"{case.per_step['lanes'] * 1e6:.2f} us per step (compiled / lanes)"
                 + (f", without probes {case.per_step_np['compiled'] * 1e6:.2f} / "
                    f"{case.per_step_np['lanes'] * 1e6:.2f}" if case.per_step_np else ""))]
        print(f"{'':<20}  " + "; ".join(info))
        for n in case.notes + ([case.skip_b] if case.skip_b else []):
            print(f"{'':<20}  {n}")
    for name, why in skipped:
        print(f"{name:<20}skipped: {why}")
    print()
    print(f"rule: lanes within 10% of compiled, or faster (median ratio <= {1 + WITHIN:.2f}); "
          "the '(b) no probes' rows are not counted")
    for kind, what in (("a", "(a) whole `ucc run`"), ("b", "(b) in-process engine")):
        if not counted[kind]:
            print(f"  {what}: nothing measured")
        elif fails[kind]:
            print(f"  {what}: does NOT hold on {len(fails[kind])} of {counted[kind]} "
                  f"rows: " + "; ".join(fails[kind]))
        else:
            print(f"  {what}: holds on all {counted[kind]} rows")
    if skipped:
        print(f"  not measured: {', '.join(n for n, _ in skipped)}")
    print(f"machine: {load()} at the end; {time.perf_counter() - t_start:.0f} s in all")
    shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

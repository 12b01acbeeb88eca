"""The repository's own networks (programs/*.yaml) lint clean, every ``lint: allow`` in
them (and in the programs they use) gives a reason and silences a warning the lint
really gives there, and the network ranges of vm/netlint/flow.py are what makes
clean_flow.yaml clean."""
import re
from pathlib import Path

import pytest

from tests.support.golden import ROOT, run_cli
from vm.loader import load_network
from vm.netlint import ALLOW, CHECKS, lint_network
from vm.netlint.context import Context
from vm.netlint.flow import Flow

NETS = sorted((ROOT / "programs").glob("*.yaml"))
CASES = ROOT / "tests" / "cli" / "netlint_cases"


def all_warnings(net) -> list:
    """Every check's warnings, the allowed ones too."""
    ctx = Context(net)
    return [d for mod in CHECKS for d in mod.check(ctx)]


def allow_lines(path: Path):
    """(line number, codes, the reason after them) of each ``lint: allow`` in a file."""
    for n, line in enumerate(path.read_text().splitlines(), 1):
        m = ALLOW.search(line)
        if m:
            yield n, re.split(r"[ ,]+", m.group(1).strip()), line[m.end():].strip(" :-")


def used_files(net) -> list[Path]:
    return [Path(net.file).resolve()] + sorted(
        {Path(p.program.path).resolve() for p in net.populations.values()})


@pytest.mark.parametrize("path", NETS, ids=[p.name for p in NETS])
def test_network_lints_clean(path):
    net = load_network(path)
    assert [f"{d.span.file}:{d.span.line}: {d.code} {d.message}" if d.span else d.message
            for d in lint_network(net)] == []


def test_ucc_lint_werror_exits_0_on_every_network():
    r = run_cli(["lint", "--werror", *(str(p.relative_to(ROOT)) for p in NETS)])
    assert r.exit_code == 0, r.stdout


def test_every_allow_has_a_reason_and_a_warning():
    """An allow comment names only codes the lint gives on its line in some network,
    and says why after them."""
    given: set[tuple[Path, int, str]] = set()
    files: set[Path] = set()
    for path in NETS:
        net = load_network(path)
        files.update(used_files(net))
        given |= {(Path(d.span.file).resolve(), d.span.line, d.code)
                  for d in all_warnings(net) if d.span and d.code.startswith("W16")}
    found = 0
    for f in sorted(files):
        for n, codes, reason in allow_lines(f):
            found += 1
            assert len(reason) >= 10, f"{f}:{n}: an allow without a reason"
            for code in codes:
                assert (f, n, code) in given, f"{f}:{n}: {code} is allowed but not given"
    assert found > 0


def test_flow_gives_the_ranges_clean_flow_relies_on():
    net = load_network(CASES / "clean_flow.yaml")
    flow = Flow(net)
    # hold.uc's `held` is declared i24: alone, R2 sends anything; in the net, S's -1..1
    assert flow.alone("R2").sends[0][0][1] == net.profile.state_range
    assert flow.payload("R2", 0) == ((-1, 1), False)
    assert flow.facts["T"].inputs[1] == (-8, 8)            # narrow: 8 x -1..1
    assert flow.facts["T"].inputs[0] == (-64, 63)          # dy: clip.uc's clipped send
    assert 1 not in flow.facts["K"].sends and 1 in flow.alone("K").sends   # spare


def test_clean_flow_warns_with_each_program_alone():
    """What clean_flow.yaml says each check would give without the network's ranges."""
    net = load_network(CASES / "clean_flow.yaml")
    ctx = Context(net)
    ctx.flow.facts = {name: ctx.flow.alone(name) for name in net.populations}
    got = sorted((Path(d.span.file).name, d.code) for mod in CHECKS for d in mod.check(ctx))
    assert got == [("clean_flow.yaml", "W1602"), ("clean_flow.yaml", "W1603"),
                   ("clean_flow.yaml", "W1603"), ("clean_flow.yaml", "W1606"),
                   ("settrace.uc", "W1604")]


def test_a_loop_that_keeps_adding_is_widened(tmp_path):
    """Two neurons that send each other their input + 1: each round of the fixpoint
    grows the ranges, so it widens them to the declared range (and stops)."""
    (tmp_path / "inc.uc").write_text(
        "neuron inc\nin x\nout o\nsend(o, min(x, 1000) + 1)\n")
    (tmp_path / "net.yaml").write_text(
        "populations:\n  A: {program: inc.uc, size: 1}\n  B: {program: inc.uc, size: 1}\n"
        "connections:\n  - {from: A.o, to: B.x, type: dense, weight: 1}\n"
        "  - {from: B.o, to: A.x, type: dense, weight: 1}\n"
        "probes: [A.o]\n")
    flow = Flow(load_network(tmp_path / "net.yaml"))
    lo, hi = flow.profile.payload_range
    assert flow.rounds < 10
    assert flow.facts["A"].inputs[0] == (lo, hi)           # sound: it does reach 1001
    assert flow.payload("A", 0)[0][1] == 1001

"""Network lint corpus: every tests/cli/netlint_cases/*.yaml carries its expected
warnings inline (``# warning[W1602]`` on the line a warning points at), and so do the
case programs a network uses (``// warning[W1604]``: a warning about an instruction
points at its .uc line); clean_*.yaml expect none.  One parametrizer checks them all,
every network lint code has a case, and ``ucc lint NET.yaml`` prints them."""
import re
from pathlib import Path

import pytest

from tests.support.golden import ROOT, run_cli
from vm.loader import load_network
from vm.netlint import CODES, lint_network
from vm.netlint.context import Context, trace_kind
from vm.netlint import traces

DIR = ROOT / "tests" / "cli" / "netlint_cases"
CASES = sorted(DIR.glob("*.yaml"))
MARK = re.compile(r"warning\[(W\d{4})\]")


def marks(path: Path) -> list[tuple[str, int, str]]:
    return [(str(path.resolve()), n, code)
            for n, line in enumerate(path.read_text().splitlines(), 1)
            for code in MARK.findall(line)]


def expected(path: Path, net) -> list[tuple[str, int, str]]:
    """The case's marks and those of the case programs its network uses."""
    progs = {Path(p.program.path).resolve() for p in net.populations.values()}
    out = marks(path)
    for prog in sorted(progs):
        if prog.parent == DIR.resolve():
            out += marks(prog)
    return sorted(out)


@pytest.mark.parametrize("path", CASES, ids=[p.name for p in CASES])
def test_netlint_case(path):
    net = load_network(path)
    got = sorted((str(Path(d.span.file).resolve()), d.span.line, d.code)
                 for d in lint_network(net))
    assert got == expected(path, net)
    if path.name.startswith("clean_"):
        assert got == []


def test_every_code_has_a_case():
    covered = {code for p in CASES for _, _, code in marks(p)}
    covered |= {code for p in DIR.glob("*.uc") for _, _, code in marks(p)}
    assert covered == set(CODES)


def test_a_spike_driven_trace_is_not_the_programs():
    """W1601 asks the connection's Learning how yK gets its value (trace_kind)."""
    net = load_network(DIR / "warn_traces.yaml")
    c = net.connections[1]
    assert trace_kind(c.learning, "y1") == "program"
    assert [d.code for d in traces.check(Context(net))] == ["W1601"]

    class Spiking:                       # a Learning whose y1 the engine keeps
        rules = c.learning.rules

        @staticmethod
        def trace_kind(name):
            return "spike" if name == "y1" else "program"

    c.learning = Spiking()
    assert list(traces.check(Context(net))) == []


def test_ucc_lint_network_file():
    r = run_cli(["lint", "tests/cli/netlint_cases/warn_drive.yaml"])
    assert r.exit_code == 0, r.output
    out = r.stdout
    assert ("tests/cli/netlint_cases/warn_drive.yaml:8:21: warning[W1602]: input port "
            "'X.drive' may receive 0..3600 in one step, outside its declared range "
            "-1000..1000") in out
    assert "|w| <= 2 x payload 0..600" in out and "x fan-in 3: 0..3600 per neuron" in out
    assert "warn_drive.yaml:9:21: warning[W1603]" in out
    # and the lint of each program it uses, once
    assert out.count("recv.uc:6:1: warning[W0104]") == 1
    r = run_cli(["lint", "--werror", "tests/cli/netlint_cases/clean_net.yaml",
                 "tests/cli/netlint_cases/warn_clips.yaml"])
    assert r.exit_code == 1
    assert r.stdout.count("recv.uc:6:1: error[W0104]") == 1
    assert "tracer.uc:7:1: error[W1604]" in r.stdout

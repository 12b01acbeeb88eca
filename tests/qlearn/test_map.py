"""`ucc map`: neurons, program sizes, cores and instructions per update."""
from pathlib import Path

from click.testing import CliRunner

from ucc.cli import main
from vm.mapping import cores_packed, cores_per_population, usage
from ucc.profile import load_profile
from vm.loader import load_network

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


def test_map_training_network():
    r = CliRunner().invoke(main, ["map", str(PROGRAMS / "qlearn.yaml"), "--turns", "3"])
    assert r.exit_code == 0, r.output
    assert "108 neurons in 21 populations" in r.output
    assert "neurocores: 21 with one population per core set" in r.output
    line = [x for x in r.output.splitlines() if x.startswith("instructions executed")][0]
    assert int(line.rsplit(":", 1)[1].replace(",", "")) > 108 * 9   # every neuron runs


def test_cores_follow_the_profile(tmp_path):
    net = load_network(PROGRAMS / "qlearn.yaml")
    uses = usage(net)
    prof = net.profile
    assert sum(cores_per_population(uses, prof).values()) == len(uses)
    assert cores_packed(uses, prof) == 1
    text = (Path(prof.path)).read_text()
    small = tmp_path / "small.toml"
    small.write_text(text.replace("neurons_per_core = 8192", "neurons_per_core = 16")
                     .replace("core_program_words = 1024", "core_program_words = 160"))
    tiny = load_profile(small)
    per = cores_per_population(uses, tiny)
    assert per["Ip"] == 72 // 16 + 1
    assert cores_packed(uses, tiny) > 3


def test_map_bad_file(tmp_path):
    r = CliRunner().invoke(main, ["map", str(tmp_path / "missing.yaml")])
    assert r.exit_code == 1 and "Traceback" not in r.output

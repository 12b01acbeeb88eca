"""The committed networks are what programs/make_qlearn.py generates (not stale)."""
import importlib.util
from pathlib import Path

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


def test_networks_are_current(tmp_path):
    spec = importlib.util.spec_from_file_location("make_qlearn", PROGRAMS / "make_qlearn.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main(tmp_path / "qlearn.yaml")
    mod.main(tmp_path / "qlearn-exact.yaml", exact=True)
    mod.main(tmp_path / "qlearn-fresh.yaml", fresh=True)
    mod.infer(tmp_path / "qlearn-infer.yaml")
    for name in ("qlearn.yaml", "qlearn-exact.yaml", "qlearn-fresh.yaml", "qlearn-infer.yaml"):
        assert (tmp_path / name).read_text() == (PROGRAMS / name).read_text(), \
            f"programs/{name} is stale: run python programs/make_qlearn.py"

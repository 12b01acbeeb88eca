"""The committed networks are what programs/make_qlearn.py generates (not stale)."""
import importlib.util
from pathlib import Path

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


def test_networks_are_current(tmp_path):
    spec = importlib.util.spec_from_file_location("make_qlearn", PROGRAMS / "make_qlearn.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    names = []
    for disc in ("paper", "tuned"):
        for variant, kw in mod.VARIANTS.items():
            names.append(mod.filename(disc, variant))
            mod.main(tmp_path / names[-1], discretization=disc, **kw)
        names.append(mod.filename(disc, "-infer"))
        mod.infer(tmp_path / names[-1], discretization=disc)
    for variant in mod.SCHEDULE_VARIANTS:
        names.append(mod.filename("paper", variant))
        mod.main(tmp_path / names[-1], variant=variant)
    names.append("qlearn-plus.yaml")
    mod.main(tmp_path / names[-1], exact=True, discretization="narrow", plus=mod.PLUS)
    assert names[:4] == ["qlearn.yaml", "qlearn-exact.yaml", "qlearn-fresh.yaml",
                         "qlearn-infer.yaml"]
    assert sorted(names) == sorted(p.name for p in PROGRAMS.glob("qlearn*.yaml"))
    for name in names:
        assert (tmp_path / name).read_text() == (PROGRAMS / name).read_text(), \
            f"programs/{name} is stale: run python programs/make_qlearn.py"

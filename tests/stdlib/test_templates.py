"""`ucc new NAME --from TEMPLATE` for every template of the library, and every library
file and template compiles and lints clean."""
from __future__ import annotations

import os

import pytest

from tests.support.golden import ROOT, run_cli
from ucc.library import library_dir, library_names, template_names, template_path

TEMPLATES = ["alif", "gate", "izhikevich", "lif", "poisson", "relay", "rf"]
LIBRARY = ["alif.uc", "fixed.uc", "izhikevich.uc", "lcg.uc", "lif.uc", "rf.uc",
           "spikes.uc", "xorshift.uc"]


def test_the_library_is_what_docs_stdlib_lists():
    assert template_names() == TEMPLATES
    assert library_names() == LIBRARY
    assert os.path.samefile(library_dir(), ROOT / "ucc" / "stdlib")


@pytest.mark.parametrize("rel", [f"ucc/stdlib/{n}" for n in LIBRARY] +
                         [f"ucc/stdlib/templates/{t}.uc" for t in TEMPLATES])
def test_lints_clean(rel):
    r = run_cli(["lint", "--werror", rel])
    assert r.exit_code == 0, r.output
    assert "0 errors, 0 warnings" in r.output


@pytest.mark.parametrize("template", TEMPLATES)
def test_new_from_template(tmp_path, template):
    out = tmp_path / "mine.uc"
    r = run_cli(["new", "mine", "--from", template, "-o", str(out)])
    assert r.exit_code == 0, r.output
    text = out.read_text()
    src = (ROOT / template_path(template)).read_text()      # (ROOT / absolute) = absolute
    assert text.startswith("// mine.uc: ") and "\nneuron mine\n" in text
    assert f"neuron {template}\n" not in text and f"ucc lint {template}.uc" not in text
    assert text.count("\n") == src.count("\n")
    r = run_cli(["lint", "--werror", str(out)])
    assert r.exit_code == 0, r.output


def test_new_from_unknown_template(tmp_path):
    r = run_cli(["new", "mine", "--from", "izhikevic", "-o", str(tmp_path / "m.uc")])
    assert r.exit_code == 1
    assert "error[E0917]: 'izhikevic' is not a template" in r.output
    assert "did you mean 'izhikevich'?" in r.output
    assert not (tmp_path / "m.uc").exists()


def test_new_without_from_is_the_starter(tmp_path):
    from ucc.starter import starter_program
    r = run_cli(["new", "mine", "-o", str(tmp_path / "m.uc")])
    assert r.exit_code == 0
    assert (tmp_path / "m.uc").read_text() == starter_program("mine")

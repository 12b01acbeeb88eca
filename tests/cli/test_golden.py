"""Golden transcripts of the ``ucc`` command: every file of tests/golden/ names its
command line and holds its expected exit status, stdout and stderr (the format:
tests/support/golden.py).  ``--help`` of every command, listings, diagnostics of bad
inputs.  Rewrite the outputs with ``pytest --update-golden`` after an intended change."""
import click
import pytest

from tests.support.golden import argv_of, command_line, goldens, run_golden

GOLDENS = goldens()


@pytest.mark.parametrize("path", GOLDENS, ids=[p.stem for p in GOLDENS])
def test_golden(request, path):
    run_golden(request, path)


def test_every_command_has_a_help_golden():
    from ucc.cli import main
    commands = main.list_commands(click.Context(main))
    assert commands, "ucc lists no command"
    helps = {tuple(argv_of(command_line(p))) for p in GOLDENS}
    missing = [c for c in [None, *commands]
               if ((c,) if c else ()) + ("--help",) not in helps]
    assert not missing, ("no tests/golden/*.txt runs 'ucc [COMMAND] --help' for: "
                         + ", ".join(c or "(ucc itself)" for c in missing))

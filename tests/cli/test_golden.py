"""Golden CLI outputs: --help of every command, listings, diagnostics of bad inputs.
Rewrite with ``pytest --update-golden`` after an intended change."""
import pytest

from golden import run_golden

HELP = ["compile", "lint", "disasm", "new", "isa", "explain"]


@pytest.mark.parametrize("cmd", HELP)
def test_help(request, cmd):
    run_golden(request, f"help_{cmd}", [cmd, "--help"])


def test_main_help_lists_core_commands(request):
    from golden import run_cli
    out = run_cli(["--help"]).stdout
    for cmd in HELP:
        assert f"  {cmd} " in out


CASES = {
    "listing_relay": ["compile", "programs/relay.uc", "-f", "listing"],
    "listing_gate": ["compile", "programs/gate.uc", "-f", "listing"],
    "listing_ratio": ["compile", "programs/examples/ratio.uc", "-f", "listing"],
    "words_gate": ["compile", "programs/gate.uc", "-f", "words"],
    "lint_warnings": ["lint", "tests/cli/inputs/warn_lint.uc"],
    "lint_warnings_json": ["lint", "tests/cli/inputs/warn_lint.uc", "--format", "json"],
    "lint_werror": ["lint", "--werror", "tests/cli/inputs/warn_lint.uc"],
    "err_syntax": ["compile", "tests/cli/inputs/err_syntax.uc", "-o", "-"],
    "err_division": ["compile", "tests/cli/inputs/err_division.uc", "-o", "-"],
    "err_unknown_name": ["lint", "tests/cli/inputs/err_unknown_name.uc"],
    "err_missing_file": ["compile", "tests/cli/inputs/no_such_file.uc"],
    "err_directory": ["compile", "tests/cli/inputs"],
    "err_bad_chip": ["compile", "programs/gate.uc", "--chip", "loihi3"],
}


@pytest.mark.parametrize("name", CASES)
def test_golden(request, name):
    pytest.importorskip("ucc.frontend")
    run_golden(request, name, CASES[name])

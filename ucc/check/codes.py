"""The diagnostic codes the .uc front end emits, with their message templates.

The codes and their titles are those of the one registry, :mod:`ucc.codes` (its
``ucc.check`` family); here each has the template of its message.  ``CODES`` is
code -> (title, message template).  ``docs/diagnostics.md`` documents each code with an
example, and ``tests/cases/err_*.uc`` triggers each one; tests keep the four in step.
Codes E0302, E0304, E0305 and E0401 mean the same as in ``ucc.backend.assemble``.
"""
from __future__ import annotations

from ..codes import CODES as REGISTRY
from ..diag import Diagnostic, DiagnosticError, Span

TEMPLATES: dict[str, str] = {
    # E00xx the compiler itself (never triggered by a test program)
    "E0001": "internal compiler error: {detail}",
    # E01xx lexical / syntax / input
    "E0100": "cannot read '{path}': {reason}",
    "E0101": "unexpected {found}; expected {expected}",
    "E0102": "unexpected character {char}",
    "E0103": "{what} nested too deeply (limit {limit})",
    "E0104": "the file is not valid UTF-8: byte {byte} cannot be decoded",
    "E0105": "source file is {size} bytes; the limit is {limit}",
    "E0106": "unexpected end of file; expected {expected}",
    "E0107": "invalid number literal '{text}'",
    # E02xx names
    "E0201": "unknown instruction '{name}'",
    "E0202": "unknown name '{name}'",
    "E0203": "'{name}' is already declared",
    "E0204": "cannot assign to {what} '{name}'",
    "E0205": "unknown function '{name}'",
    "E0206": "inline function '{name}' calls itself",
    "E0207": "'{name}' takes {n} argument(s), got {got}",
    "E0208": "{what} '{name}' cannot be used as a value",
    "E0209": "inline function '{name}' returns no value",
    "E0210": "'{name}' is reserved ({why}) and cannot be declared",
    "E0211": "'return' must be the last statement of an inline fn",
    "E0212": "the value of '{name}(...)' is not used",
    # E03xx operands / types / labels
    "E0301": "{mnemonic}: operand {n} must be {kind}",
    "E0302": "{what} = {value} is outside [{lo}, {hi}]",
    "E0303": "{mnemonic} takes {n} operand(s), got {got}",
    "E0304": "label '{name}' is defined twice",
    "E0305": "undefined label '{name}'",
    "E0306": "branch to '{name}' goes backward",
    "E0307": "constant {value} does not fit {bits} bits",
    "E0308": "{what} {value} is outside {lo}..{hi}",
    "E0309": "invalid type '{text}'",
    "E0310": "{what} must be a constant expression",
    # E04xx limits of the chip profile
    "E0401": "program needs {n} words; the profile allows {limit}",
    "E0402": "out of registers: {detail}",
    "E0403": "{n} input ports; the profile allows {limit}",
    "E0404": "{n} output ports; the profile allows {limit}",
    "E0405": "trace y{k} does not exist; the profile has y1..y{n}",
    # E05xx not in the ISA
    "E0501": "'{op}' is not supported: the ISA has no division",
    "E0502": "float literal '{text}' outside fx(...)",
    "E0503": "'{name}' is not in the ISA",
    # E06xx include
    "E0601": "cannot include '{path}': no such file",
    "E0602": "include cycle: {chain}",
    "E0603": "an included file may hold only const, inline fn and include; found {what}",
    # E07xx control flow
    "E0701": "unreachable code after '{after}'",
}

# code -> (title from the registry, message template)
CODES: dict[str, tuple[str, str]] = {c: (REGISTRY[c].summary, t)
                                     for c, t in TEMPLATES.items()}


def err(code: str, message: str, span: Span | None = None, *notes: str) -> DiagnosticError:
    """A DiagnosticError for a registered code (asserts the code is registered)."""
    assert code in CODES, code
    return DiagnosticError(Diagnostic("error", code, message, span, [n for n in notes if n]))


def diag(code: str, message: str, span: Span | None = None, *notes: str) -> Diagnostic:
    assert code in CODES, code
    return Diagnostic("error", code, message, span, [n for n in notes if n])

"""The registry of every diagnostic code the .uc front end emits.

One place: code -> (short title, message template).  ``docs/diagnostics.md`` documents
each code with an example, and ``tests/cases/err_*.uc`` triggers each one; a test keeps
the three in step.  Codes E0302, E0304, E0305 and E0401 mean the same as in
``ucc.backend.assemble``.
"""
from __future__ import annotations

from ..diag import Diagnostic, DiagnosticError, Span

CODES: dict[str, tuple[str, str]] = {
    # E00xx the compiler itself (never triggered by a test program)
    "E0001": ("internal compiler error", "internal compiler error: {detail}"),
    # E01xx lexical / syntax / input
    "E0100": ("cannot read source", "cannot read '{path}': {reason}"),
    "E0101": ("unexpected token", "unexpected {found}; expected {expected}"),
    "E0102": ("unexpected character", "unexpected character {char}"),
    "E0103": ("nesting too deep", "{what} nested too deeply (limit {limit})"),
    "E0104": ("invalid UTF-8", "the file is not valid UTF-8: byte {byte} cannot be decoded"),
    "E0105": ("file too large", "source file is {size} bytes; the limit is {limit}"),
    "E0106": ("unexpected end of file", "unexpected end of file; expected {expected}"),
    "E0107": ("invalid number literal", "invalid number literal '{text}'"),
    # E02xx names
    "E0201": ("unknown mnemonic", "unknown instruction '{name}'"),
    "E0202": ("unknown name", "unknown name '{name}'"),
    "E0203": ("duplicate declaration", "'{name}' is already declared"),
    "E0204": ("read-only", "cannot assign to {what} '{name}'"),
    "E0205": ("unknown function", "unknown function '{name}'"),
    "E0206": ("recursive inline function", "inline function '{name}' calls itself"),
    "E0207": ("wrong number of arguments", "'{name}' takes {n} argument(s), got {got}"),
    "E0208": ("not a value", "{what} '{name}' cannot be used as a value"),
    "E0209": ("no return value", "inline function '{name}' returns no value"),
    "E0210": ("reserved name", "'{name}' is reserved ({why}) and cannot be declared"),
    "E0211": ("misplaced return", "'return' must be the last statement of an inline fn"),
    "E0212": ("unused value", "the value of '{name}(...)' is not used"),
    # E03xx operands / types / labels
    "E0301": ("wrong operand kind", "{mnemonic}: operand {n} must be {kind}"),
    "E0302": ("operand out of range", "{what} = {value} is outside [{lo}, {hi}]"),
    "E0303": ("wrong operand count", "{mnemonic} takes {n} operand(s), got {got}"),
    "E0304": ("duplicate label", "label '{name}' is defined twice"),
    "E0305": ("undefined label", "undefined label '{name}'"),
    "E0306": ("backward branch", "branch to '{name}' goes backward"),
    "E0307": ("constant overflow", "constant {value} does not fit {bits} bits"),
    "E0308": ("value outside declared range", "{what} {value} is outside {lo}..{hi}"),
    "E0309": ("invalid type", "invalid type '{text}'"),
    "E0310": ("not a constant", "{what} must be a constant expression"),
    # E04xx limits of the chip profile
    "E0401": ("program too long", "program needs {n} words; the profile allows {limit}"),
    "E0402": ("out of registers", "out of registers: {detail}"),
    "E0403": ("too many input ports", "{n} input ports; the profile allows {limit}"),
    "E0404": ("too many output ports", "{n} output ports; the profile allows {limit}"),
    "E0405": ("trace out of range", "trace y{k} does not exist; the profile has y1..y{n}"),
    # E05xx not in the ISA
    "E0501": ("no division", "'{op}' is not supported: the ISA has no division"),
    "E0502": ("no floating point", "float literal '{text}' outside fx(...)"),
    "E0503": ("no transcendental functions", "'{name}' is not in the ISA"),
    # E06xx include
    "E0601": ("include not found", "cannot include '{path}': no such file"),
    "E0602": ("include cycle", "include cycle: {chain}"),
    "E0603": ("not a declaration", "an included file may hold only const, inline fn and "
                                   "include; found {what}"),
    # E07xx control flow
    "E0701": ("unreachable code", "unreachable code after '{after}'"),
}


def err(code: str, message: str, span: Span | None = None, *notes: str) -> DiagnosticError:
    """A DiagnosticError for a registered code (asserts the code is registered)."""
    assert code in CODES, code
    return DiagnosticError(Diagnostic("error", code, message, span, [n for n in notes if n]))


def diag(code: str, message: str, span: Span | None = None, *notes: str) -> Diagnostic:
    assert code in CODES, code
    return Diagnostic("error", code, message, span, [n for n in notes if n])

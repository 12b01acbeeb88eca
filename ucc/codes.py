"""The one registry of every error and warning code ucc emits.

``CODES`` maps each stable code to its one-line summary and to the part of ucc that
emits it (a module or package: ``ucc.check`` is the ``.uc`` front end, ``vm`` the VM).
Everything that needs the list of codes reads it here: ``ucc explain CODE`` (which
prints the code's entry of ``docs/diagnostics.md``), the front end's checker
(:mod:`ucc.check.codes`: the message templates), the linter (each check in
:mod:`ucc.lint` takes the codes emitted by its module) and the command line
(:func:`ucc.cli.fail`).  ``tests/cli/test_code_registry.py`` keeps it in step with the
sources (every ``"E0123"``/``"W0123"`` literal of ucc and vm is registered) and with
``docs/diagnostics.md`` (every code has an entry there, every code there is registered).

Families: E00xx-E07xx the ``.uc`` front end; E090x object files; E091x, E0999 the
command line; E092x ``ucc eval``; E093x ``ucc experiment``/``report``; E11xx network
files and run requests; E13xx programs loaded by the VM; E14xx learning rules; E15xx
run-time faults; W0xxx ``ucc lint`` of programs (``ucc.lint``), but W093x ``ucc
report``'s rows left out; W16xx ``ucc lint`` of network files (``vm.netlint``).

Pure data (no imports of ucc or vm): every layer may import it, and it lists the VM's
codes without importing the VM.
"""
from __future__ import annotations


class Code:
    """One code: its one-line summary (lower case, no final full stop) and the module
    or package that emits it."""
    __slots__ = ("summary", "where")

    def __init__(self, summary: str, where: str):
        self.summary = summary
        self.where = where

    def __repr__(self) -> str:
        return f"Code({self.summary!r}, {self.where!r})"


def _family(where: str, codes: dict[str, str]) -> dict[str, Code]:
    return {c: Code(s, where) for c, s in codes.items()}


CODES: dict[str, Code] = {
    # E00xx-E07xx: the .uc front end (ucc.check.codes has their message templates).
    # E0302, E0304, E0305 and E0401 are also the assembler's (ucc.backend.assemble).
    **_family("ucc.check", {
        "E0001": "internal compiler error",
        "E0100": "cannot read source",
        "E0101": "unexpected token",
        "E0102": "unexpected character",
        "E0103": "nesting too deep",
        "E0104": "invalid UTF-8",
        "E0105": "file too large",
        "E0106": "unexpected end of file",
        "E0107": "invalid number literal",
        "E0201": "unknown mnemonic",
        "E0202": "unknown name",
        "E0203": "duplicate declaration",
        "E0204": "read-only",
        "E0205": "unknown function",
        "E0206": "recursive inline function",
        "E0207": "wrong number of arguments",
        "E0208": "not a value",
        "E0209": "no return value",
        "E0210": "reserved name",
        "E0211": "misplaced return",
        "E0212": "unused value",
        "E0301": "wrong operand kind",
        "E0302": "operand out of range",
        "E0303": "wrong operand count",
        "E0304": "duplicate label",
        "E0305": "undefined label",
        "E0306": "backward branch",
        "E0307": "constant overflow",
        "E0308": "value outside declared range",
        "E0309": "invalid type",
        "E0310": "not a constant",
        "E0401": "program too long",
        "E0402": "out of registers",
        "E0403": "too many input ports",
        "E0404": "too many output ports",
        "E0405": "trace out of range",
        "E0501": "no division",
        "E0502": "no floating point",
        "E0503": "no transcendental functions",
        "E0601": "include not found",
        "E0602": "include cycle",
        "E0603": "not a declaration",
        "E0701": "unreachable code",
    }),
    # E090x: object files (.ucx)
    **_family("ucc.backend", {
        "E0901": "not a ucc object file",
        "E0902": "an object word does not decode under the chip profile",
        "E0903": "no such object file",
        "E0904": "an object's register or port index is outside the chip profile",
    }),
    # E091x, E0999: the command line
    **_family("ucc.cli", {
        "E0910": "cannot read an input file",
        "E0911": "cannot write an output file",
        "E0912": "unusable chip profile",
        "E0913": "bad program name for `ucc new`",
        "E0914": "output file exists",
        "E0915": "unknown diagnostic code for `ucc explain`",
        "E0916": "a file of the wrong kind for the command",
        "E0917": "unknown template for `ucc new --from`",
        "E0918": "a command needs an optional package that is not installed",
        "E0919": "out of memory (more than vm.cost's estimate was needed or allowed)",
        "E0999": "internal error (a bug in ucc: please report it)",
    }),
    **_family("ucc.cli.eval", {
        "E0920": "not a ucc-policy/1 file (bad JSON, format, features, sizes, values)",
    }),
    **_family("ucc.cli.experiment", {
        "E0930": "bad experiment parameters or output folder",
        "W0931": "`ucc report --drop-bad-rows`: a row of agents.csv left out",
    }),
    # E11xx: network files (vm.yamlnode, vm.loader) and run requests
    **_family("vm", {
        "E1100": "the network file cannot be read",
        "E1101": "not YAML",
        "E1102": "a YAML value that cannot be constructed",
        "E1103": "wrong type",
        "E1104": "a key appears twice",
        "E1105": "unknown key or keyword",
        "E1106": "missing key",
        "E1107": "integer out of range",
        "E1110": "unusable chip profile in a network file",
        "E1111": "program file not found",
        "E1112": "not a .uc/.ucx program",
        "E1113": ".ucx compiled for another profile",
        "E1114": "unknown register in params / init",
        "E1115": "size mismatch",
        "E1116": "bad init expression",
        "E1117": "unknown population",
        "E1118": "unknown port",
        "E1119": "weight does not fit weight_bits",
        "E1120": "bad probe",
        "E1121": "policy.connection names no connection",
        "E1122": "a synapse, index or connection name listed twice",
        "E1123": "connection too large",
        "E1124": "more populations, connections, probes or injections than a network may have",
        "E1130": "bad run request",
        "E1131": "bad connection probe (connection, variable or sampling interval)",
        "E1132": "a probe name that is both a population and a connection",
        "E1133": "probes would need more memory than allowed",
        "E1134": "a run that needs more memory than this machine has",
    }),
    # E114x: policies in and out of the VM (vm.policy)
    **_family("vm.policy", {
        "E1140": "the network's policy section does not fit a policy",
        "E1141": "cannot write policies there",
        "E1142": "not a usable ucc-policy/1 file for this network",
    }),
    # E13xx, E14xx: programs and learning rules as the VM loads them
    **_family("vm", {
        "E1301": "an object word does not decode (VM)",
        "E1302": "a branch that is not forward (VM)",
        "E1401": "learning-rule syntax error",
        "E1402": "two learning rules for one target",
        "E1403": "a learning trace or parameter the connection cannot have",
        "E1404": "learning rules that mix epochs (uK with different K)",
    }),
    # E15xx: run-time faults (vm.faults.VMFault, reported by `ucc run`)
    **_family("ucc.cli.run", {
        "E1501": "run-time fault: overflow under --strict",
        "E1502": "run-time fault: cycle budget exceeded",
        "E1503": "run-time fault: an input port's value outside its declared range under "
                 "--strict",
    }),
    # W0xxx: ucc lint, one check per module
    **_family("ucc.lint.unused", {
        "W0101": "input port is never read",
        "W0102": "state register is never used",
        "W0103": "parameter is never read",
        "W0104": "output port is never sent on",
    }),
    **_family("ucc.lint.uninit", {
        "W0201": "temporary register read before it is written on some path",
    }),
    **_family("ucc.lint.shifts", {
        "W0301": "signed right shift of a possibly negative value without chosen rounding",
        "W0302": "shift by the state width or more",
    }),
    **_family("ucc.lint.overflow", {
        "W0401": "possible overflow: result may exceed the destination's range",
        "W0403": "a value outside a state register's declared range may be stored in it",
    }),
    **_family("ucc.lint.mixing", {
        "W0402": "saturating and wrapping arithmetic mixed on one value",
    }),
    **_family("ucc.lint.cycles", {
        "W0501": "worst-case cycles per step exceed the profile's cycle budget",
    }),
    **_family("ucc.lint.sends", {
        "W0601": "output port sent twice on one path through a time step",
    }),
    # W16xx: ucc lint NET.yaml, the network checks (vm.netlint, one per module)
    **_family("vm.netlint.traces", {
        "W1601": "a learning rule reads a post trace the post program never sets",
    }),
    **_family("vm.netlint.drive", {
        "W1602": "the drive into an input port can exceed the port's declared range",
        "W1603": "the drive into an input port can exceed the accumulator's range",
    }),
    **_family("vm.netlint.clips", {
        "W1604": "a trace value can clip to the profile's trace range",
    }),
    **_family("vm.netlint.ports", {
        "W1605": "an input port nothing connects to or injects into",
        "W1606": "an output port nothing reads",
        "W1607": "a population nothing reads",
    }),
    **_family("vm.netlint.probes", {
        "W1608": "a probe of a value that never changes",
    }),
    **_family("vm.netlint.chip", {
        "W1609": "a network that needs more neurocores than one chip has",
    }),
}


def summary(code: str) -> str | None:
    """The one-line summary of a code, or None for an unknown code."""
    c = CODES.get(code)
    return c.summary if c else None


def emitted_by(where: str) -> dict[str, str]:
    """code -> summary of the codes a module (or package) declares, in code order."""
    return {c: v.summary for c, v in sorted(CODES.items()) if v.where == where}

"""Instruction word layout, derived from the ISA table and a chip profile.

The opcode occupies the top ``opcode_bits`` of the word; the operand fields follow in
operand order, each as wide as the profile says for its kind.  :func:`self_check`
verifies that every format fits the word, that no two fields overlap, that opcodes are
unique and fit the opcode field, and that mnemonics are unique.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..profile import Profile
from .table import BY_OPCODE, INSTRUCTIONS, IMM_KINDS, Instr


class EncodingError(Exception):
    pass


def field_width(kind: str, p: Profile) -> int:
    return p.field_width(kind)


def operand_range(kind: str, p: Profile) -> tuple[int, int]:
    """The values an operand of this kind may take under profile ``p`` (inclusive)."""
    w = field_width(kind, p)
    if kind in ("rd", "ra", "rb"):
        return 0, p.registers - 1
    if kind in ("simm", "wimm"):
        return -(1 << (w - 1)), (1 << (w - 1)) - 1
    if kind == "pin":
        return 0, p.input_ports - 1
    if kind == "pout":
        return 0, p.output_ports - 1
    if kind == "tr":
        return 1, p.traces
    if kind == "target":
        return 0, p.program_words
    return 0, (1 << w) - 1


@dataclass(frozen=True)
class Field:
    kind: str
    lsb: int
    width: int

    @property
    def mask(self) -> int:
        return ((1 << self.width) - 1) << self.lsb


def layout(ins: Instr, p: Profile) -> list[Field]:
    pos = p.word_bits - p.opcode_bits
    fields = []
    for kind in ins.operands:
        w = field_width(kind, p)
        pos -= w
        fields.append(Field(kind, pos, w))
    return fields


def self_check(p: Profile) -> list[str]:
    """Return a list of problems with the ISA table under profile ``p`` (empty = sound)."""
    problems = []
    seen_op: dict[int, str] = {}
    seen_name: set[str] = set()
    for ins in INSTRUCTIONS:
        if ins.mnemonic in seen_name:
            problems.append(f"duplicate mnemonic {ins.mnemonic}")
        seen_name.add(ins.mnemonic)
        if ins.opcode in seen_op:
            problems.append(f"opcode {ins.opcode:#x} of {ins.mnemonic} collides with "
                            f"{seen_op[ins.opcode]}")
        seen_op[ins.opcode] = ins.mnemonic
        if not 0 <= ins.opcode < (1 << p.opcode_bits):
            problems.append(f"opcode {ins.opcode:#x} of {ins.mnemonic} does not fit "
                            f"{p.opcode_bits} bits")
        if len([k for k in ins.operands if k in IMM_KINDS]) > 1:
            problems.append(f"{ins.mnemonic} has more than one immediate")
        fields = layout(ins, p)
        opmask = ((1 << p.opcode_bits) - 1) << (p.word_bits - p.opcode_bits)
        used = opmask
        for f in fields:
            if f.lsb < 0:
                problems.append(f"{ins.mnemonic}: field {f.kind} does not fit the "
                                f"{p.word_bits}-bit word")
                continue
            if used & f.mask:
                problems.append(f"{ins.mnemonic}: field {f.kind} overlaps another field")
            used |= f.mask
        if ins.sem is None and ins.klass in ("alu", "branch"):
            problems.append(f"{ins.mnemonic}: {ins.klass} instruction without semantics")
    return problems


def encode(ins: Instr, values: list[int], p: Profile) -> int:
    """Encode one instruction with already-checked operand values into a word."""
    word = ins.opcode << (p.word_bits - p.opcode_bits)
    for f, v in zip(layout(ins, p), values):
        lo, hi = operand_range(f.kind, p)
        if not lo <= v <= hi:
            raise EncodingError(f"{ins.mnemonic}: operand {f.kind}={v} outside [{lo}, {hi}]")
        word |= (v & ((1 << f.width) - 1)) << f.lsb
    return word


def decode(word: int, p: Profile) -> tuple[Instr, list[int]]:
    """Decode a word into (instruction, operand values); raises EncodingError if invalid."""
    if not 0 <= word < (1 << p.word_bits):
        raise EncodingError(f"word {word:#x} does not fit {p.word_bits} bits")
    opcode = word >> (p.word_bits - p.opcode_bits)
    ins = BY_OPCODE.get(opcode)
    if ins is None:
        raise EncodingError(f"word {word:#010x}: unknown opcode {opcode:#x}")
    values = []
    used = ((1 << p.opcode_bits) - 1) << (p.word_bits - p.opcode_bits)
    for f in layout(ins, p):
        raw = (word >> f.lsb) & ((1 << f.width) - 1)
        used |= f.mask
        if f.kind in ("simm", "wimm") and raw >> (f.width - 1):
            raw -= 1 << f.width
        lo, hi = operand_range(f.kind, p)
        if not lo <= raw <= hi:
            raise EncodingError(f"word {word:#010x}: {ins.mnemonic} operand {f.kind}={raw} "
                                f"outside [{lo}, {hi}]")
        values.append(raw)
    if word & ~used:
        raise EncodingError(f"word {word:#010x}: {ins.mnemonic} has nonzero unused bits")
    return ins, values

"""The ucc instruction set: table, encoding, kernels."""
from .table import BY_NAME, BY_OPCODE, INSTRUCTIONS, MNEMONICS, Instr  # noqa: F401

"""The ISA table: the single source of truth for ucc's microcode.

One entry per instruction: mnemonic, opcode, operand list (which fixes the encoding
format), cycle cost, overflow policy, a one-line description and one small semantics
function.  The parser's mnemonics, the checker, the encoder/decoder, the disassembler,
both VM engines, the linter and ``docs/isa.md`` all derive from :data:`INSTRUCTIONS`.

Operand kinds (field widths come from the chip profile, see ``ucc.isa.encoding``):

====== ============================================================== ============
kind   meaning                                                        width key
====== ============================================================== ============
rd     destination register                                           reg_bits
ra, rb source registers                                               reg_bits
simm   signed immediate                                               imm_bits
uimm   unsigned immediate                                             imm_bits
wimm   signed wide immediate                                          wide_imm_bits
hi     unsigned upper-bits immediate (bits above imm_bits)            state-imm
sh     unsigned shift / field-width immediate (0..2^shift_bits-1)     shift_bits
pin    input port (dendritic accumulator) index                       port_bits
pout   output port index                                              port_bits
tr     post-synaptic trace index (1-based: y1, y2, ...)               port_bits
target absolute branch target (word address), forward only            addr_bits
====== ============================================================== ============

Semantics functions take the kernel ``m`` (see ``ucc.isa.kernels``) and the operand
values ``a`` (= register ra), ``b`` (= register rb) and ``i`` (the immediate, a Python
int) and return the *exact* result; the instruction's policy then bounds it.  Branch
semantics return the condition.  Register-amount shifts use the low 5 bits of rb as an
unsigned amount (0..31); shifting by the state width or more is defined: ``sll``/``srl``
give 0, ``sra`` gives 0 or -1.
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Iterator

# Instruction classes: what an engine does with the semantics function's result.
ALU = "alu"        # rd <- bound(sem(m, a, b, i))
BRANCH = "branch"  # if sem(m, a, b, i): pc <- target
JUMP = "jump"      # pc <- target
READ = "read"      # rd <- accumulator[pin]
SEND = "send"      # output port pout <- spike with payload ra
TRACE = "trace"    # post-synaptic trace y[tr] <- clip(ra, trace range)
END = "end"        # stop this neuron's program for this step
NOP = "nop"

OPERAND_KINDS = ("rd", "ra", "rb", "simm", "uimm", "wimm", "hi", "sh", "pin", "pout",
                 "tr", "target")
REG_KINDS = ("rd", "ra", "rb")
IMM_KINDS = ("simm", "uimm", "wimm", "hi", "sh")


@dataclass(frozen=True)
class Instr:
    mnemonic: str
    opcode: int
    operands: tuple[str, ...]
    klass: str
    cycles: int
    policy: str
    doc: str
    sem: Callable | None = field(default=None, compare=False)
    group: str = ""

    @property
    def reads(self) -> tuple[str, ...]:
        """Register operands this instruction reads."""
        return tuple(k for k in self.operands if k in ("ra", "rb"))

    @property
    def writes_rd(self) -> bool:
        return "rd" in self.operands

    @property
    def imm_kind(self) -> str | None:
        for k in self.operands:
            if k in IMM_KINDS:
                return k
        return None

    def syntax(self) -> str:
        return (self.mnemonic + " " + ", ".join(self.operands)).strip()


INSTRUCTIONS: list[Instr] = []


def _op(mnemonic: str, opcode: int, operands: str, klass: str, *, cycles: int = 1,
        policy: str = "exact", doc: str, group: str):
    ops = tuple(x.strip() for x in operands.split(",") if x.strip())

    def register(fn: Callable | None) -> Callable | None:
        INSTRUCTIONS.append(Instr(mnemonic, opcode, ops, klass, cycles, policy, doc, fn, group))
        return fn
    return register


def _plain(mnemonic, opcode, operands, klass, **kw):
    _op(mnemonic, opcode, operands, klass, **kw)(None)


G_ARITH = "Arithmetic"
G_MUL = "Multiply"
G_LOGIC = "Bitwise"
G_SHIFT = "Shifts"
G_CMP = "Compare and select"
G_MOVE = "Moves and constants"
G_PORT = "Ports and traces"
G_CTRL = "Control"

# ---------------------------------------------------------------- arithmetic
@_op("add", 0x01, "rd, ra, rb", ALU, policy="wrap", doc="rd = ra + rb", group=G_ARITH)
def _add(m, a, b, i): return a + b

@_op("sub", 0x02, "rd, ra, rb", ALU, policy="wrap", doc="rd = ra - rb", group=G_ARITH)
def _sub(m, a, b, i): return a - b

@_op("adds", 0x03, "rd, ra, rb", ALU, policy="sat", doc="rd = ra + rb, saturating", group=G_ARITH)
def _adds(m, a, b, i): return a + b

@_op("subs", 0x04, "rd, ra, rb", ALU, policy="sat", doc="rd = ra - rb, saturating", group=G_ARITH)
def _subs(m, a, b, i): return a - b

@_op("addm", 0x05, "rd, ra, rb", ALU, policy="mod",
     doc="rd = ra + rb modulo 2^width (intended wrap: never an overflow event)", group=G_ARITH)
def _addm(m, a, b, i): return a + b

@_op("addi", 0x06, "rd, ra, simm", ALU, policy="wrap", doc="rd = ra + simm", group=G_ARITH)
def _addi(m, a, b, i): return a + i

@_op("addsi", 0x07, "rd, ra, simm", ALU, policy="sat", doc="rd = ra + simm, saturating",
     group=G_ARITH)
def _addsi(m, a, b, i): return a + i

@_op("neg", 0x08, "rd, ra", ALU, policy="wrap", doc="rd = -ra", group=G_ARITH)
def _neg(m, a, b, i): return -a

@_op("abs", 0x09, "rd, ra", ALU, policy="sat", doc="rd = |ra|, saturating (|-2^23| = 2^23-1)",
     group=G_ARITH)
def _abs(m, a, b, i): return abs(a)

# ---------------------------------------------------------------- multiply
@_op("mul", 0x0A, "rd, ra, rb", ALU, cycles=2, policy="wrap",
     doc="rd = low width bits of ra * rb (the product is exact before wrapping)", group=G_MUL)
def _mul(m, a, b, i): return a * b

@_op("mulm", 0x0B, "rd, ra, rb", ALU, cycles=2, policy="mod",
     doc="rd = ra * rb modulo 2^width (intended wrap: LCGs, hashes)", group=G_MUL)
def _mulm(m, a, b, i): return a * b

@_op("mulsh", 0x0C, "rd, ra, rb, sh", ALU, cycles=3, policy="sat",
     doc="rd = floor(ra * rb / 2^sh): exact 2*width-bit product, arithmetic shift "
         "(rounds toward -inf), saturating", group=G_MUL)
def _mulsh(m, a, b, i): return (a * b) >> i

@_op("mulshr", 0x0D, "rd, ra, rb, sh", ALU, cycles=3, policy="sat",
     doc="rd = floor(ra * rb / 2^sh + 1/2): exact product, rounded to nearest "
         "(ties toward +inf), saturating", group=G_MUL)
def _mulshr(m, a, b, i): return (a * b + ((1 << i) >> 1)) >> i

# ---------------------------------------------------------------- bitwise
@_op("and", 0x10, "rd, ra, rb", ALU, doc="rd = ra & rb", group=G_LOGIC)
def _and(m, a, b, i): return a & b

@_op("or", 0x11, "rd, ra, rb", ALU, doc="rd = ra | rb", group=G_LOGIC)
def _or(m, a, b, i): return a | b

@_op("xor", 0x12, "rd, ra, rb", ALU, doc="rd = ra ^ rb", group=G_LOGIC)
def _xor(m, a, b, i): return a ^ b

@_op("not", 0x13, "rd, ra", ALU, doc="rd = ~ra", group=G_LOGIC)
def _not(m, a, b, i): return ~a

@_op("andi", 0x14, "rd, ra, uimm", ALU, doc="rd = ra & uimm (zero-extended)", group=G_LOGIC)
def _andi(m, a, b, i): return a & i

@_op("ori", 0x15, "rd, ra, uimm", ALU, policy="mod",
     doc="rd = ra | uimm (zero-extended)", group=G_LOGIC)
def _ori(m, a, b, i): return a | i

@_op("xori", 0x16, "rd, ra, uimm", ALU, policy="mod",
     doc="rd = ra ^ uimm (zero-extended)", group=G_LOGIC)
def _xori(m, a, b, i): return a ^ i

@_op("zext", 0x17, "rd, ra, sh", ALU, policy="mod",
     doc="rd = the low sh bits of ra, zero-extended (sh >= width: rd = ra)", group=G_LOGIC)
def _zext(m, a, b, i): return a & ((1 << i) - 1)

@_op("sext", 0x18, "rd, ra, sh", ALU, policy="mod",
     doc="rd = the low sh bits of ra, sign-extended (sh = 0: 0; sh >= width: rd = ra)",
     group=G_LOGIC)
def _sext(m, a, b, i):
    if i == 0:
        return a & 0
    return ((a & ((1 << i) - 1)) ^ (1 << (i - 1))) - (1 << (i - 1))

# ---------------------------------------------------------------- shifts
@_op("sll", 0x20, "rd, ra, rb", ALU, policy="wrap",
     doc="rd = ra << (rb & 31)", group=G_SHIFT)
def _sll(m, a, b, i): return a << (b & 31)

@_op("srl", 0x21, "rd, ra, rb", ALU, policy="mod",
     doc="rd = (ra as unsigned width bits) >> (rb & 31), logical", group=G_SHIFT)
def _srl(m, a, b, i): return (a & m.mask) >> (b & 31)

@_op("sra", 0x22, "rd, ra, rb", ALU,
     doc="rd = ra >> (rb & 31), arithmetic (rounds toward -inf)", group=G_SHIFT)
def _sra(m, a, b, i): return a >> (b & 31)

@_op("srar", 0x23, "rd, ra, rb", ALU, policy="sat",
     doc="rd = floor(ra / 2^(rb & 31) + 1/2): arithmetic shift rounded to nearest "
         "(ties toward +inf)", group=G_SHIFT)
def _srar(m, a, b, i):
    s = b & 31
    return (a + ((1 << s) >> 1)) >> s

@_op("slli", 0x24, "rd, ra, sh", ALU, policy="wrap", doc="rd = ra << sh", group=G_SHIFT)
def _slli(m, a, b, i): return a << i

@_op("srli", 0x25, "rd, ra, sh", ALU, policy="mod",
     doc="rd = (ra as unsigned width bits) >> sh, logical", group=G_SHIFT)
def _srli(m, a, b, i): return (a & m.mask) >> i

@_op("srai", 0x26, "rd, ra, sh", ALU,
     doc="rd = ra >> sh, arithmetic (rounds toward -inf)", group=G_SHIFT)
def _srai(m, a, b, i): return a >> i

@_op("srari", 0x27, "rd, ra, sh", ALU, policy="sat",
     doc="rd = floor(ra / 2^sh + 1/2): arithmetic shift rounded to nearest (ties toward +inf)",
     group=G_SHIFT)
def _srari(m, a, b, i): return (a + ((1 << i) >> 1)) >> i

# ---------------------------------------------------------------- compare / select
@_op("slt", 0x28, "rd, ra, rb", ALU, doc="rd = 1 if ra < rb else 0", group=G_CMP)
def _slt(m, a, b, i): return m.b2i(a < b)

@_op("sle", 0x29, "rd, ra, rb", ALU, doc="rd = 1 if ra <= rb else 0", group=G_CMP)
def _sle(m, a, b, i): return m.b2i(a <= b)

@_op("seq", 0x2A, "rd, ra, rb", ALU, doc="rd = 1 if ra == rb else 0", group=G_CMP)
def _seq(m, a, b, i): return m.b2i(a == b)

@_op("sne", 0x2B, "rd, ra, rb", ALU, doc="rd = 1 if ra != rb else 0", group=G_CMP)
def _sne(m, a, b, i): return m.b2i(a != b)

@_op("slti", 0x2C, "rd, ra, simm", ALU, doc="rd = 1 if ra < simm else 0", group=G_CMP)
def _slti(m, a, b, i): return m.b2i(a < i)

@_op("min", 0x2D, "rd, ra, rb", ALU, doc="rd = min(ra, rb)", group=G_CMP)
def _min(m, a, b, i): return m.min(a, b)

@_op("max", 0x2E, "rd, ra, rb", ALU, doc="rd = max(ra, rb)", group=G_CMP)
def _max(m, a, b, i): return m.max(a, b)

# ---------------------------------------------------------------- moves and constants
@_op("mov", 0x30, "rd, ra", ALU, doc="rd = ra", group=G_MOVE)
def _mov(m, a, b, i): return a

@_op("ldi", 0x31, "rd, wimm", ALU, doc="rd = wimm (sign-extended wide immediate)", group=G_MOVE)
def _ldi(m, a, b, i): return i

@_op("lui", 0x32, "rd, hi", ALU, policy="mod",
     doc="rd = hi << imm_bits (upper bits; then ori fills the low bits)", group=G_MOVE)
def _lui(m, a, b, i): return i << m.imm_bits

# ---------------------------------------------------------------- ports and traces
_plain("rdin", 0x38, "rd, pin", READ,
       doc="rd = the dendritic accumulator of input port pin (this step's weighted sum)",
       group=G_PORT)
_plain("send", 0x39, "pout, ra", SEND, cycles=2,
       doc="emit a graded spike with payload ra on output port pout (delivered next step)",
       group=G_PORT)
_plain("trace", 0x3A, "tr, ra", TRACE,
       doc="set post-synaptic trace y<tr> = ra, clipped to the trace range", group=G_PORT)

# ---------------------------------------------------------------- control
@_op("beq", 0x3B, "ra, rb, target", BRANCH, doc="if ra == rb: goto target", group=G_CTRL)
def _beq(m, a, b, i): return a == b

@_op("bne", 0x3C, "ra, rb, target", BRANCH, doc="if ra != rb: goto target", group=G_CTRL)
def _bne(m, a, b, i): return a != b

@_op("blt", 0x3D, "ra, rb, target", BRANCH, doc="if ra < rb: goto target", group=G_CTRL)
def _blt(m, a, b, i): return a < b

@_op("bge", 0x3E, "ra, rb, target", BRANCH, doc="if ra >= rb: goto target", group=G_CTRL)
def _bge(m, a, b, i): return a >= b

@_op("bz", 0x33, "ra, target", BRANCH, doc="if ra == 0: goto target", group=G_CTRL)
def _bz(m, a, b, i): return a == 0

@_op("bnz", 0x34, "ra, target", BRANCH, doc="if ra != 0: goto target", group=G_CTRL)
def _bnz(m, a, b, i): return a != 0

@_op("bltz", 0x35, "ra, target", BRANCH, doc="if ra < 0: goto target", group=G_CTRL)
def _bltz(m, a, b, i): return a < 0

@_op("bgez", 0x36, "ra, target", BRANCH, doc="if ra >= 0: goto target", group=G_CTRL)
def _bgez(m, a, b, i): return a >= 0

_plain("jmp", 0x37, "target", JUMP, doc="goto target (forward only)", group=G_CTRL)
_plain("nop", 0x00, "", NOP, doc="do nothing for one cycle", group=G_CTRL)
_plain("end", 0x3F, "", END, doc="end this neuron's program for this time step", group=G_CTRL)


BY_NAME: dict[str, Instr] = {ins.mnemonic: ins for ins in INSTRUCTIONS}
BY_OPCODE: dict[int, Instr] = {ins.opcode: ins for ins in INSTRUCTIONS}
MNEMONICS: tuple[str, ...] = tuple(ins.mnemonic for ins in INSTRUCTIONS)
GROUPS: tuple[str, ...] = (G_ARITH, G_MUL, G_LOGIC, G_SHIFT, G_CMP, G_MOVE, G_PORT, G_CTRL)


@contextmanager
def extended(*added: Instr) -> Iterator[None]:
    """The table with the instructions ``added`` for the duration of a ``with`` block:
    the assembler, the decoder and every VM engine then know them from their entries
    alone (the tests add a made-up instruction this way).  The parser's keyword list
    (:data:`MNEMONICS`) is not extended: programs using them are assembled directly."""
    for ins in added:
        if ins.mnemonic in BY_NAME or ins.opcode in BY_OPCODE:
            raise ValueError(f"'{ins.mnemonic}' ({ins.opcode:#x}) is already in the table")
    for ins in added:
        INSTRUCTIONS.append(ins)
        BY_NAME[ins.mnemonic] = ins
        BY_OPCODE[ins.opcode] = ins
    try:
        yield
    finally:
        for ins in added:
            INSTRUCTIONS.remove(ins)
            del BY_NAME[ins.mnemonic], BY_OPCODE[ins.opcode]

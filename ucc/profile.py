"""Chip profiles: every limit of the chip, as data.

A profile is a TOML file (see ``ucc/profiles/loihi2.toml``).  The checker, encoder, linter
and VM read limits from a :class:`Profile` only.
"""
from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:                                   # Python 3.10: tomllib's own source, as tomli
    import tomli as tomllib

from .isa.table import INSTRUCTIONS     # noqa: E402 - after the tomllib choice

PROFILE_DIR = Path(__file__).parent / "profiles"
MAX_PROFILE_BYTES = 1 << 20      # a chip profile is a few dozen lines

_PUBLIC = ("cores_per_chip", "neurons_per_core", "state_bits", "payload_bits",
           "weight_bits", "tag_bits", "trace_bits")
_ASSUMED_INT = ("word_bits", "opcode_bits", "reg_bits", "registers", "imm_bits",
                "wide_imm_bits", "shift_bits", "addr_bits", "port_bits", "input_ports",
                "output_ports", "traces", "program_words", "core_program_words",
                "core_state_words", "cycle_budget")


OPTIONAL = ("delay_bits",)         # keys a profile may leave out (their default applies)
# the values ucc can model, per key (inclusive): widths that fit the engines' 64-bit
# arithmetic with a product of two values, counts the loaders can allocate
RANGES = {
    "cores_per_chip": (1, 1 << 16), "neurons_per_core": (1, 1 << 20),
    "state_bits": (8, 32), "payload_bits": (8, 32), "weight_bits": (2, 16),
    "tag_bits": (2, 16), "trace_bits": (2, 16), "word_bits": (16, 64),
    "opcode_bits": (4, 16), "reg_bits": (2, 8), "registers": (4, 256),
    "imm_bits": (4, 32), "wide_imm_bits": (4, 32), "shift_bits": (3, 6),
    "addr_bits": (4, 16), "port_bits": (1, 8), "input_ports": (1, 256),
    "output_ports": (1, 256), "traces": (1, 8), "program_words": (1, 1 << 16),
    "core_program_words": (1, 1 << 20), "core_state_words": (1, 1 << 26),
    "cycle_budget": (1, 1 << 16), "delay_bits": (1, 16),
}


class ProfileError(Exception):
    """A profile file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class Profile:
    name: str
    description: str
    cores_per_chip: int
    neurons_per_core: int
    state_bits: int
    payload_bits: int
    weight_bits: int
    tag_bits: int
    trace_bits: int
    word_bits: int
    opcode_bits: int
    reg_bits: int
    registers: int
    imm_bits: int
    wide_imm_bits: int
    shift_bits: int
    addr_bits: int
    port_bits: int
    input_ports: int
    output_ports: int
    traces: int
    program_words: int
    core_program_words: int
    core_state_words: int
    cycle_budget: int
    accumulator: str
    delay_bits: int = 6            # learning-engine delay variable d (Lava's tag_2), unsigned
    path: str = ""

    def field_width(self, kind: str) -> int:
        """The bits of an instruction word's operand field of this kind (ucc.isa.table's
        operand kinds; ucc.isa.encoding lays the fields out)."""
        return {
            "rd": self.reg_bits, "ra": self.reg_bits, "rb": self.reg_bits,
            "simm": self.imm_bits, "uimm": self.imm_bits, "wimm": self.wide_imm_bits,
            "hi": self.state_bits - self.imm_bits, "sh": self.shift_bits,
            "pin": self.port_bits, "pout": self.port_bits, "tr": self.port_bits,
            "target": self.addr_bits,
        }[kind]

    # ---- derived ranges (two's complement) ----
    @staticmethod
    def srange(bits: int) -> tuple[int, int]:
        return -(1 << (bits - 1)), (1 << (bits - 1)) - 1

    @staticmethod
    def urange(bits: int) -> tuple[int, int]:
        return 0, (1 << bits) - 1

    @property
    def state_range(self) -> tuple[int, int]:
        return self.srange(self.state_bits)

    @property
    def weight_range(self) -> tuple[int, int]:
        return self.srange(self.weight_bits)

    @property
    def tag_range(self) -> tuple[int, int]:
        return self.srange(self.tag_bits)

    @property
    def trace_range(self) -> tuple[int, int]:
        return self.srange(self.trace_bits)

    @property
    def payload_range(self) -> tuple[int, int]:
        return self.srange(self.payload_bits)

    def public_keys(self) -> tuple[str, ...]:
        return _PUBLIC

    def assumed_keys(self) -> tuple[str, ...]:
        return _ASSUMED_INT + ("accumulator",)


def _validate(p: Profile, where: str) -> None:
    def bad(key: str, msg: str) -> ProfileError:
        return ProfileError(f"{where}: key '{key}': {msg}")

    for k in _PUBLIC + _ASSUMED_INT + OPTIONAL:
        v = getattr(p, k)
        if not isinstance(v, int) or isinstance(v, bool) or v <= 0:
            raise bad(k, f"expected a positive integer, got {v!r}")
        lo, hi = RANGES[k]
        if not lo <= v <= hi:
            raise bad(k, f"{v:,} is outside the {lo:,} .. {hi:,} ucc supports"
                         + (" (Loihi's delays are 6 bits)" if k == "delay_bits" else ""))
    if p.accumulator not in ("saturate", "wrap"):
        raise bad("accumulator", f"expected 'saturate' or 'wrap', got {p.accumulator!r}")
    for k in ("weight_bits", "tag_bits", "trace_bits"):
        if getattr(p, k) > p.state_bits:
            raise bad(k, f"may not be wider than the state ({p.state_bits} bits)")

    if p.registers > (1 << p.reg_bits):
        raise bad("registers", f"{p.registers} registers do not fit a {p.reg_bits}-bit field")
    if p.input_ports > (1 << p.port_bits) or p.output_ports > (1 << p.port_bits):
        raise bad("port_bits", "the port counts do not fit the port field")
    if p.program_words > (1 << p.addr_bits):
        raise bad("program_words", f"{p.program_words} words are not addressable with "
                                   f"{p.addr_bits} address bits")
    if p.imm_bits > p.state_bits or p.wide_imm_bits > p.state_bits:
        raise bad("imm_bits", "immediates may not be wider than the state")
    if p.shift_bits > p.state_bits.bit_length():
        raise bad("shift_bits", f"shift amounts up to {(1 << p.shift_bits) - 1} exceed the "
                                f"{p.state_bits}-bit state")
    top = max(ins.opcode for ins in INSTRUCTIONS)
    if top >= 1 << p.opcode_bits:
        raise bad("opcode_bits", f"{p.opcode_bits} bits cannot hold opcode {top:#x} "
                                 f"(at least {top.bit_length()})")
    for ins in INSTRUCTIONS:
        widths = [p.field_width(k) for k in ins.operands]
        if p.opcode_bits + sum(widths) > p.word_bits:
            parts = " + ".join([f"opcode {p.opcode_bits}"] +
                               [f"{k} {w}" for k, w in zip(ins.operands, widths)])
            raise bad("word_bits", f"{p.word_bits} bits cannot hold the fields of "
                                   f"'{ins.mnemonic}': {parts} = "
                                   f"{p.opcode_bits + sum(widths)} bits")


def builtin_profiles() -> list[str]:
    """The names of the chip profiles that ship with ucc."""
    return sorted(x.stem for x in PROFILE_DIR.glob("*.toml"))


def load_profile(name_or_path: str | Path | None = None) -> Profile:
    """Load a profile by name (``loihi2``) or by path to a TOML file."""
    if name_or_path is None:
        name_or_path = "loihi2"
    path = Path(name_or_path)
    if not path.suffix and not path.exists():
        path = PROFILE_DIR / f"{name_or_path}.toml"
    where = str(name_or_path)
    if path.exists() and not path.is_file():
        raise ProfileError(f"{where}: not a regular file (a chip profile is a TOML file)")
    try:
        from .files import read_regular
        data = tomllib.loads(read_regular(path, MAX_PROFILE_BYTES).decode("utf-8"))
    except FileNotFoundError:
        known = ", ".join(builtin_profiles())
        from .diag import did_you_mean, did_you_mean_file
        near = did_you_mean_file(name_or_path) if Path(name_or_path).suffix else \
            did_you_mean(where, builtin_profiles())
        raise ProfileError(f"{where}: no such chip profile (built in: {known})"
                           + (f"; {near}" if near else "")) from None
    except OSError as e:
        raise ProfileError(f"{where}: cannot read chip profile: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise ProfileError(f"{where}: cannot read chip profile: {e}") from None
    except tomllib.TOMLDecodeError as e:
        raise ProfileError(f"{where}: not a valid TOML chip profile: {e}") from None
    except ValueError as e:                 # an integer of over 4,300 digits
        from .diag import python_error_text
        raise ProfileError(f"{where}: not a valid chip profile: "
                           f"{python_error_text(e)}") from None
    except RecursionError:
        raise ProfileError(f"{where}: not a valid chip profile: arrays or tables nested "
                           f"too deeply") from None
    fields = {f.name for f in dataclasses.fields(Profile)} - {"path"}
    flat: dict = {"name": data.get("name", path.stem),
                  "description": data.get("description", "")}
    for section in ("public", "assumed"):
        sec = data.get(section, {})
        if not isinstance(sec, dict):
            raise ProfileError(f"{where}: [{section}] must be a table")
        for k, v in sec.items():
            if k not in fields:
                raise ProfileError(f"{where}: [{section}] unknown key '{k}'")
            flat[k] = v
    missing = sorted(fields - set(flat) - set(OPTIONAL))
    if missing:
        raise ProfileError(f"{where}: missing keys: {', '.join(missing)}")
    prof = Profile(**flat, path=str(path))
    _validate(prof, where)
    return prof


DEFAULT = None


def default_profile() -> Profile:
    global DEFAULT
    if DEFAULT is None:
        DEFAULT = load_profile("loihi2")
    return DEFAULT

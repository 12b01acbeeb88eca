"""The ISA table checks itself under every shipped profile, and catches broken ones."""
import dataclasses

import pytest

from ucc.isa import encoding, table
from ucc.isa.table import Instr
from ucc.profile import PROFILE_DIR, default_profile, load_profile

from pathlib import Path

# every shipped profile, plus a narrower test geometry
PROFILES = sorted(PROFILE_DIR.glob("*.toml")) + sorted((Path(__file__).parent / "profiles").glob("*.toml"))


@pytest.mark.parametrize("path", PROFILES, ids=[p.stem for p in PROFILES])
def test_every_profile_is_sound(path):
    assert encoding.self_check(load_profile(path)) == []


def test_too_narrow_word_is_caught():
    p = dataclasses.replace(default_profile(), word_bits=20)
    problems = encoding.self_check(p)
    assert any("does not fit" in s for s in problems)


def test_too_few_opcode_bits_is_caught():
    p = dataclasses.replace(default_profile(), opcode_bits=5)
    assert any("does not fit 5 bits" in s for s in encoding.self_check(p))


@pytest.fixture
def broken_table(monkeypatch):
    def install(extra):
        monkeypatch.setattr(encoding, "INSTRUCTIONS", table.INSTRUCTIONS + extra)
        return encoding.self_check(default_profile())
    return install


def test_opcode_collision_is_caught(broken_table):
    dup = Instr("addx", 0x01, ("rd", "ra", "rb"), "alu", 1, "wrap", "dup", lambda m, a, b, i: a)
    assert any("collides with add" in s for s in broken_table([dup]))


def test_duplicate_mnemonic_is_caught(broken_table):
    dup = Instr("add", 0x3D - 0x30, ("rd", "ra", "rb"), "alu", 1, "wrap", "dup",
                lambda m, a, b, i: a)
    assert any("duplicate mnemonic add" in s for s in broken_table([dup]))


def test_field_overflow_is_caught(broken_table):
    wide = Instr("wide", 0x0E, ("rd", "ra", "rb", "wimm"), "alu", 1, "wrap", "too wide",
                 lambda m, a, b, i: a)
    assert any("wide: field wimm does not fit" in s for s in broken_table([wide]))


def test_two_immediates_and_missing_semantics_are_caught(broken_table):
    two = Instr("twoimm", 0x0F, ("rd", "sh", "sh"), "alu", 1, "wrap", "two imms", None)
    problems = broken_table([two])
    assert any("more than one immediate" in s for s in problems)
    assert any("without semantics" in s for s in problems)


def test_field_overlap_is_caught(monkeypatch):
    """A layout bug that places two fields on the same bits is reported."""
    real = encoding.layout

    def bad_layout(ins, p):
        fields = real(ins, p)
        if len(fields) >= 2:
            fields[1] = encoding.Field(fields[1].kind, fields[0].lsb, fields[1].width)
        return fields
    monkeypatch.setattr(encoding, "layout", bad_layout)
    assert any("overlaps another field" in s for s in encoding.self_check(default_profile()))

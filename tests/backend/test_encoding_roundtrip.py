"""encode/decode round trip, fuzzed with hypothesis over every instruction and every
operand range, driven by the ISA table and the profile."""
import pytest
from hypothesis import given, settings, strategies as st

from ucc.isa.encoding import EncodingError, decode, encode, operand_range
from ucc.isa.table import INSTRUCTIONS
from ucc.profile import PROFILE_DIR, load_profile

from pathlib import Path

# every shipped profile, plus a narrower test geometry (28-bit words, 8 registers)
PROFILES = [load_profile(p) for p in sorted(PROFILE_DIR.glob("*.toml")) +
            sorted((Path(__file__).parent / "profiles").glob("*.toml"))]


def operands(ins, p):
    return st.tuples(*[st.integers(*operand_range(k, p)) for k in ins.operands])


@pytest.mark.parametrize("ins", INSTRUCTIONS, ids=[i.mnemonic for i in INSTRUCTIONS])
@pytest.mark.parametrize("p", PROFILES, ids=[p.name for p in PROFILES])
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_encode_decode_roundtrip(ins, p, data):
    vals = list(data.draw(operands(ins, p)))
    word = encode(ins, vals, p)
    assert 0 <= word < (1 << p.word_bits)
    got, back = decode(word, p)
    assert got is ins and back == vals


@pytest.mark.parametrize("ins", INSTRUCTIONS, ids=[i.mnemonic for i in INSTRUCTIONS])
def test_operand_extremes_roundtrip(ins):
    p = PROFILES[0]
    for pick in (0, 1):
        vals = [operand_range(k, p)[pick] for k in ins.operands]
        assert decode(encode(ins, vals, p), p) == (ins, vals)


@pytest.mark.parametrize("ins", [i for i in INSTRUCTIONS if i.operands],
                         ids=[i.mnemonic for i in INSTRUCTIONS if i.operands])
def test_out_of_range_operand_is_refused(ins):
    p = PROFILES[0]
    lo, hi = operand_range(ins.operands[0], p)
    vals = [operand_range(k, p)[0] for k in ins.operands]
    vals[0] = hi + 1
    with pytest.raises(EncodingError):
        encode(ins, vals, p)


@settings(max_examples=300, deadline=None)
@given(st.integers(0, (1 << 32) - 1))
def test_any_word_decodes_or_is_refused_and_reencodes(word):
    p = PROFILES[0]
    try:
        ins, vals = decode(word, p)
    except EncodingError:
        return
    assert encode(ins, vals, p) == word

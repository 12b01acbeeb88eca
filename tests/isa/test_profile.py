"""Chip profiles: the default loads, limits are read from data, bad profiles are diagnosed."""
import pytest

from ucc.profile import ProfileError, load_profile


def test_default_profile_has_public_loihi2_numbers():
    p = load_profile()
    assert p.name == "loihi2"
    assert (p.cores_per_chip, p.neurons_per_core) == (128, 8192)
    assert (p.state_bits, p.payload_bits, p.weight_bits) == (24, 24, 8)
    assert (p.tag_bits, p.trace_bits) == (8, 7)
    assert p.state_range == (-(1 << 23), (1 << 23) - 1)
    assert p.weight_range == (-128, 127)


def _write(tmp_path, text):
    f = tmp_path / "chip.toml"
    f.write_text(text)
    return f


def _variant(tmp_path, old, new):
    from ucc.profile import PROFILE_DIR
    text = (PROFILE_DIR / "loihi2.toml").read_text()
    assert old in text
    return _write(tmp_path, text.replace(old, new))


def test_profile_by_path_overrides_limits(tmp_path):
    p = load_profile(_variant(tmp_path, "registers = 16", "registers = 8"))
    assert p.registers == 8


@pytest.mark.parametrize("old,new,key", [
    ("registers = 16", "registers = 17", "registers"),
    ("weight_bits = 8", "weight_bits = 0", "weight_bits"),
    ("program_words = 256", "program_words = 4096", "program_words"),
    ('accumulator = "saturate"', 'accumulator = "clip"', "accumulator"),
    ("cycle_budget = 256", "cycle_budget = 256\nbogus = 1", "bogus"),
])
def test_bad_profile_names_the_key(tmp_path, old, new, key):
    with pytest.raises(ProfileError) as e:
        load_profile(_variant(tmp_path, old, new))
    assert key in str(e.value)


def test_missing_and_malformed_profiles(tmp_path):
    with pytest.raises(ProfileError, match="no such chip profile"):
        load_profile("nonexistent-chip")
    with pytest.raises(ProfileError, match="not a valid TOML"):
        load_profile(_write(tmp_path, "name = [unclosed"))
    with pytest.raises(ProfileError, match="missing keys"):
        load_profile(_write(tmp_path, 'name = "x"\n[public]\nstate_bits = 24\n'))

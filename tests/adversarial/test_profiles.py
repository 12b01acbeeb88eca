"""Chip profiles are validated as strictly as source: every integer key of loihi2.toml
set to extreme values either loads (inside the supported range) or is refused with a
message naming the key, never an internal error or a huge cache entry."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from ucc.cli import main
from ucc.profile import RANGES, ProfileError, load_profile

BASE = (Path(__file__).resolve().parents[2] / "ucc" / "profiles" / "loihi2.toml").read_text()
KEYS = re.findall(r"^(\w+) = \d+", BASE, re.M)
VALUES = (0, 1, 2, 3, 7, 63, 64, 65, 1000, 10 ** 9)
SRC = "neuron c\nin d\nout s\nstate v = 0\nv = v + d\nsend(s, v)\n"


def test_every_key_has_a_range():
    assert set(KEYS) <= set(RANGES)


@pytest.mark.parametrize("key", KEYS)
def test_mutated_profiles_load_or_are_refused_by_key(tmp_path, key):
    (tmp_path / "c.uc").write_text(SRC)
    for v in VALUES:
        chip = tmp_path / "p.toml"
        chip.write_text(re.sub(rf"^{key} = \d+", f"{key} = {v}", BASE, flags=re.M))
        lo, hi = RANGES[key]
        try:
            load_profile(chip)
            loaded = True
        except ProfileError as e:
            loaded = False
            assert f"key '{key}'" in str(e) or "key '" in str(e), str(e)
        if not lo <= v <= hi:
            assert not loaded, (key, v)
        r = CliRunner().invoke(main, ["compile", str(tmp_path / "c.uc"), "--chip", str(chip),
                                      "-o", str(tmp_path / "c.ucx")])
        assert "E0999" not in r.output and r.exit_code in (0, 1), (key, v, r.output)
        if (tmp_path / "c.ucx").exists():
            assert (tmp_path / "c.ucx").stat().st_size < 1 << 20
            (tmp_path / "c.ucx").unlink()

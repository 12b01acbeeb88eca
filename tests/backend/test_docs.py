"""docs/isa.md is generated from the ISA table and must not be stale."""
from pathlib import Path

from ucc.docgen import generate, isa_md
from ucc.isa.table import INSTRUCTIONS

DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_isa_md_is_current():
    assert isa_md() == DOCS / "isa.md"               # the checkout's, in a checkout
    assert isa_md().read_text(encoding="utf-8") == generate(), \
        "docs/isa.md is stale: run `ucc isa --write`"


def test_isa_md_mentions_every_instruction_with_its_encoding():
    text = generate()
    for ins in INSTRUCTIONS:
        assert f"`{ins.syntax()}`" in text
        assert f"`{ins.opcode:#04x}`[31:26]" in text


def test_isa_md_follows_the_profile():
    from pathlib import Path

    from ucc.profile import load_profile
    narrow = load_profile(Path(__file__).parent / "profiles" / "narrow.toml")
    text = generate(narrow)
    assert "28-bit words" in text and "`0x01`[27:22] rd[21:19] ra[18:16] rb[15:13]" in text


def test_profile_md_explains_every_key_in_its_section():
    from ucc.profile import default_profile
    text = (DOCS / "profile.md").read_text(encoding="utf-8")
    public, assumed = text.split("## `[assumed]`")
    p = default_profile()
    for key in p.public_keys():
        assert f"| `{key}` |" in public, key
    for key in p.assumed_keys():
        assert f"| `{key}` |" in assumed, key

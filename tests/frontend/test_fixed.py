"""The library's fixed.uc, checked numerically with the ISA semantics."""
from __future__ import annotations

import math
from pathlib import Path

from tests.support.uc_eval import run

from ucc.frontend import lower_file
from ucc.profile import default_profile

ROOT = Path(__file__).resolve().parents[2]
LIB = ROOT / "ucc" / "stdlib" / "fixed.uc"
HOST = str(ROOT / "tests" / "_test_host.uc")   # never written: source= given


def prog(body: str):
    src = 'include <fixed.uc>\nparam a: i24 = 0\nparam b: i24 = 0\nstate y: i24 = 0\n' + body
    return lower_file(HOST, default_profile(), src)


def test_recip12_accuracy_over_domain():
    p = default_profile()
    lp = prog("y = recip12(b)\n")
    words = sum(1 for it in lp.body if hasattr(it, "mnemonic"))
    assert words <= 20
    worst = 0
    for b in range(2048, 8193):
        y = run(lp, p, {"b": b})[0]["y"]
        err = abs(y - round(2 ** 24 / b))
        worst = max(worst, err)
    assert worst <= 1, worst            # the bound documented in fixed.uc


def test_div12():
    p = default_profile()
    lp = prog("y = div12(a, b)\n")
    for a, b in [(4096, 4096), (1000, 3000), (-2048, 8192), (4000, 2048), (-7, 5000)]:
        y = run(lp, p, {"a": a, "b": b})[0]["y"]
        assert abs(y - a * 4096 / b) <= 0.5 + abs(a) / 4096 + 1e-9, (a, b, y)


def test_clamp():
    p = default_profile()
    lp = prog("y = clamp(a, -127, 126)\n")
    for a in (-1000, -128, -127, 0, 126, 127, 5000):
        assert run(lp, p, {"a": a})[0]["y"] == max(-127, min(126, a))
    lp = prog("y = clamp(a, b, 10)\n")
    assert run(lp, p, {"a": -5, "b": -3})[0]["y"] == -3


def test_sin_cos_small_angle():
    p = default_profile()
    ls, lc = prog("y = sin12(a)\n"), prog("y = cos12(a)\n")
    for k in range(-1712, 1713, 37):              # [-0.418, 0.418] rad in Q12
        x = k / 4096
        s = run(ls, p, {"a": k})[0]["y"] / 4096
        c = run(lc, p, {"a": k})[0]["y"] / 4096
        assert abs(s - math.sin(x)) < 0.012
        assert abs(c - math.cos(x)) < 0.002


def test_recip12n_over_the_whole_range():
    p = default_profile()
    lp = prog("y = recip12n(b)\n")
    words = sum(1 for it in lp.body if hasattr(it, "mnemonic"))
    assert words <= 70, words
    bs = sorted({int(round(3 * 1.0007 ** i)) for i in range(0, 15000)} |
                set(range(3, 300)) | set(range(4000, 4200)) | {2 ** 23 - 1, 2 ** 22, 8191, 8192})
    bs = [b for b in bs if 3 <= b < 2 ** 23]
    worst_rel = worst_abs_small = 0.0
    for b in bs:
        y = run(lp, p, {"b": b})[0]["y"]
        exact = 2 ** 24 / b
        if b <= 4096:
            worst_rel = max(worst_rel, abs(y - exact) / exact)
        else:
            worst_abs_small = max(worst_abs_small, abs(y - round(exact)))
    assert worst_rel <= 2.5e-4, worst_rel          # the bounds documented in fixed.uc
    assert worst_abs_small <= 1, worst_abs_small

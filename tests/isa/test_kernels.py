"""The scalar and array kernels bound results identically (the engines' shared meaning)."""
import numpy as np
from hypothesis import given, strategies as st

from ucc.isa.kernels import Array, Scalar

S, A = Scalar(24), Array(24)
LO, HI = -(1 << 23), (1 << 23) - 1


@given(st.integers(-(1 << 50), 1 << 50), st.sampled_from(["wrap", "sat", "mod"]))
def test_bound_agrees(v, policy):
    rs, os_ = S.bound(v, policy)
    ra, oa = A.bound(np.array([v], dtype=np.int64), policy)
    assert rs == int(ra[0]) and bool(os_) == bool(oa[0])
    assert LO <= rs <= HI


def test_bound_edges():
    assert S.bound(HI + 1, "wrap") == (LO, True)
    assert S.bound(LO - 1, "wrap") == (HI, True)
    assert S.bound(HI + 1, "sat") == (HI, True)
    assert S.bound(LO - 5, "sat") == (LO, True)
    assert S.bound(HI + 1, "mod") == (LO, False)
    assert S.bound(-1, "wrap") == (-1, False)

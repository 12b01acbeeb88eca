"""ucc/CartPole-v0 against gymnasium's CartPoleEnv: one step from the same state.

Accelerations are recovered from the velocity changes (dv / tau) and compared with
the paper's error budget (0.03632 rad/s^2, 0.00166 m/s^2) plus the exact fixed-point
allowance (:func:`ucc.envs.fidelity.allowance`: half a Q12 unit of velocity per step,
0.5/4096/0.02 = 0.0061035, and tau's Q24 rounding).  The paper's own sin/cos exceed
its budget for |theta| > ~0.16 rad (docs/cartpole.md), so over the whole box the bound
is the neuron's measured model error instead, and the samples over the paper's
budget must all lie at large |theta|.  Numbers: docs/env.md.
"""
from __future__ import annotations

import numpy as np
import pytest

from ucc.envs import fidelity as F
from ucc.envs.cartpole import VMCartPoleEnv

N = 300      # states per set; x 2 actions


@pytest.fixture(scope="module")
def pair():
    return F.make_pair()


@pytest.fixture(scope="module")
def narrow(pair):
    rng = np.random.default_rng(20261214)
    return F.compare(F.random_states(rng, N, theta_max=F.SIN_OK_THETA), pair=pair)


@pytest.fixture(scope="module")
def full(pair):
    rng = np.random.default_rng(7)
    return F.compare(F.random_states(rng, N), pair=pair)


def test_allowance_is_half_a_q12_unit_per_step():
    assert F.HALF_LSB == 0.5 / 4096 / 0.02 == 0.006103515625
    assert 9e-7 < F.TAU_REL < 1e-6
    assert F.allowance(F.PAPER["theta_acc"], 16.0) == pytest.approx(0.042439, abs=1e-6)


def test_within_the_paper_budget_where_its_sin_cos_hold(narrow):
    """|theta| <= 0.155 rad: every sample within budget + allowance."""
    assert len(narrow["theta"]) == 2 * N
    bad = F.over_budget(narrow, F.PAPER)
    assert not bad.any(), (narrow["theta_acc_err"].max(), narrow["x_acc_err"].max())
    assert narrow["theta_acc_err"].max() <= F.allowance(F.PAPER["theta_acc"], 16)
    assert narrow["x_acc_err"].max() <= F.allowance(F.PAPER["x_acc"], 16)


def test_whole_box_within_the_model_bound(full):
    """|theta| <= 12 degrees: within the neuron's measured model error + allowance, and
    over the paper's budget only where the paper's sin approximation is off."""
    assert not F.over_budget(full, F.MODEL).any()
    bad = F.over_budget(full, F.PAPER)
    assert np.all(np.abs(full["theta"][bad]) > F.SIN_OK_THETA)
    assert bad.mean() < 0.05


def test_positions_are_euler_with_the_old_velocity(full, narrow):
    """x' = x + tau x_dot, theta' likewise: only the Q12 rounding (half a unit)."""
    for r in (full, narrow):
        assert r["x_err"].max() <= 0.5 / 4096 + 1e-9
        assert r["theta_err"].max() <= 0.5 / 4096 + 1e-9


def test_termination_agrees_except_at_the_threshold(full, pair):
    rng = np.random.default_rng(3)
    edge = F.compare(F.threshold_states(rng, N), pair=pair)
    for r in (full, edge):
        dis = r["term_vm"] != r["term_gym"]
        assert not (dis & ~r["near_threshold"]).any()
    # the edge set really exercises both outcomes, and near-threshold disagreements
    # are rare
    assert 0.2 < edge["term_gym"].mean() < 0.8
    assert (edge["term_vm"] != edge["term_gym"]).mean() < 0.05
    assert full["term_gym"].any()


def test_resets_are_uniform_on_pm_005():
    n = 2500
    q = F.reset_states(VMCartPoleEnv(), n, seed=99)
    assert q.shape == (n, 4) and q.min() >= -204 and q.max() <= 204
    vals = q / 4096
    assert np.abs(vals).max() <= 0.05
    # each coordinate, and all together: KS against U(-0.05, 0.05) ...
    for v in [vals[:, k] for k in range(4)] + [vals.reshape(-1)]:
        assert F.ks_uniform(v, -0.05, 0.05) < F.ks_critical(len(v))
    # ... and chi-square against the 409 equally likely values -204..204
    chi, df = F.chi_square_bins(q.reshape(-1))
    assert chi < F.CHI2_999[df]
    chi, df = F.chi_square_bins(q.reshape(-1), bins=20)
    assert chi < F.CHI2_999[df]
    # not a constant stream: the four coordinates of one reset are nearly uncorrelated
    c = np.corrcoef(q.T)
    assert np.abs(c - np.eye(4)).max() < 0.1


def test_statistics_detect_a_bad_reset():
    """The KS and chi-square checks have teeth."""
    rng = np.random.default_rng(0)
    wide = rng.uniform(-0.06, 0.06, 10000)
    assert F.ks_uniform(wide, -0.05, 0.05) > F.ks_critical(len(wide))
    skew = np.round(rng.triangular(-0.05, 0.0, 0.05, 10000) * 4096).astype(int)
    assert F.chi_square_bins(skew)[0] > F.CHI2_999[9]

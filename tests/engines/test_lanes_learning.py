"""The learning shortcuts of the lanes and compiled engines against the reference, over
many steps in one call (where their skip memos live): rules whose every term
has x0 (skipped on all-zero x0 columns), the re-application that decides a synapse's
change flag, and stochastic rounding, with sparse per-agent spikes and traces."""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

from tests.support import diff as D
from tests.support.diff import TRACE_PROG as PROG
from tests.support.diff import final_states
from tests.support.vmbuild import lanes_available

if not lanes_available():                    # pragma: no cover
    pytest.skip("no C++ compiler for the lanes engine", allow_module_level=True)

RULES = [
    ("dt = 2*u0*y1 - u0*t", "dw = 2^-1*x0*t", "nearest"),           # the paper's
    ("dt = 2*u0*y1 - u0*t", "dw = 2^-1*x0*t", "stochastic"),
    # the weight first: it reads the tag as it was before this step's update (the row
    # path's row fill must give the x0 != 0 synapses their old tags back)
    ("dw = 2^-1*x0*t", "dt = 2*u0*y1 - u0*t", "nearest"),
    ("dt = x0*y1 - 2^-2*t", "dw = 3*2^-2*x0*y1 + 2^-3*x0*w", "nearest"),
    ("dt = x0*y1 - 2^-2*t", "dw = 3*2^-2*x0*y1 + 2^-3*x0*w", "stochastic"),
    ("dt = 2^-1*x0", "dw = x0*t - 2^-3*w", "stochastic"),
]


@pytest.mark.parametrize("rule", RULES, ids=[f"{r[1]}-{r[2]}" for r in RULES])
def test_learning_shortcuts_agree_with_reference(rule):
    regs = [[0, 0, 0]] * D.NREGS
    net = D.build(PROG, regs, D.SIZE, rule)
    # per-agent, per-neuron r5 in {-1, 0, 1}: some neurons spike every step with a
    # constant trace (x0 and y1 unchanged: only the change flags decide what runs),
    # others never; one injection at the start moves every tag
    ref, lanes, comp = final_states(net, ("reference", "lanes", "compiled"), 17,
                                    (1, 2, 30, 5), 5)
    D.assert_same(ref, lanes)
    D.assert_same(ref, comp)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(prog=D.programs(),
       regs=D.REGS, value=D.values, learn=D.LEARN)
def test_random_programs_in_one_call_agree(prog, regs, value, learn):
    # several steps per call: idle skipping (and its temporaries) and the learning memos
    # act across steps, which step-by-step comparisons never see
    net = D.build(prog, regs, D.SIZE, learn)
    ref, lanes, comp = final_states(net, ("reference", "lanes", "compiled"), 9, (3, 5), value)
    D.assert_same(ref, lanes)
    D.assert_same(ref, comp)


@pytest.mark.parametrize("rule", [
    ("dt = 4*u0*y1 - u0*t", "dw = 2^-1*x0*t", "nearest"),        # the row path, clipping
    ("dt = 3*y1 - t + 2^-1*y1", "dw = x0", "nearest"),            # a 'free' rule without u0
    ("dt = 4*u1*y1 - u0*t", "dw = 2^-1*x0*t", "nearest"),         # uK, K >= 1, in the rest
    # found in review: t*t is not the target cancelling; an x0 term beside a cancelling
    # target is dropped on x0 = 0 synapses (it was pasted into the row loop)
    ("dt = 2*u0*y1 - t*t", "dw = 2^-1*x0*t", "nearest"),
    ("dt = x0*y1 + 2*u0*y1 - u0*t", "dw = 2^-1*x0*t", "nearest"),
    ("dt = x0*w + y1 - t", "dw = x0", "nearest"),
])
@pytest.mark.parametrize("value", [5, 60])
def test_row_path_rules_agree_with_reference(rule, value):
    # on synapses with x0 = 0 a rule whose own target cancels takes one value per row;
    # with traces near 63 it clips (the clip counters and the dirty marks then matter)
    net = D.build(PROG, [[0, 0, 0]] * D.NREGS, D.SIZE, rule)
    ref, lanes, comp = final_states(net, ("reference", "lanes", "compiled"), 17,
                                    (1, 2, 30, 5), value)
    D.assert_same(ref, lanes)
    D.assert_same(ref, comp)

"""The library's other neuron models run in the VM: resonate-and-fire bit-exact with a
model of Lava's fixed-point equations (tests/stdlib/models.py), the rest by what they
are for (adaptation, Izhikevich's regular spiking, relay, gate, Poisson rates)."""
from __future__ import annotations

import os

import numpy as np

from tests.stdlib.models import MAX, lava_rf_step
from tests.support.harness import Neuron
from ucc.library import template_path


def neuron(name, **kw):
    return Neuron(os.path.abspath(template_path(name)), **kw)


def test_rf_is_bit_exact_with_lava_fixed_point():
    rng = np.random.default_rng(7)
    n_ = 200
    cos = rng.integers(-4095, 4096, n_)
    sin = rng.integers(-4095, 4096, n_)
    vth = np.where(rng.random(n_) < 0.5, rng.integers(0, 4096, n_),
                   rng.integers(0, MAX, n_))
    re0 = rng.integers(-MAX + 1, MAX, n_)
    im0 = rng.integers(-MAX + 1, MAX, n_)
    n = neuron("rf", size=n_, params={"cos": list(map(int, cos)), "sin": list(map(int, sin)),
                                      "vth": list(map(int, vth))},
               init={"re": list(map(int, re0)), "im": list(map(int, im0))})
    re, im = re0.astype(np.int64), im0.astype(np.int64)
    clips = spikes_seen = 0
    for step in range(300):
        big = (step // 30) % 2 == 0
        a_re = rng.integers(-65536, 65536, n_) if big else rng.integers(-50, 51, n_)
        a_im = rng.integers(-65536, 65536, n_) if big else np.zeros(n_, dtype=np.int64)
        out = n.step(a_re=a_re[None, :], a_im=a_im[None, :])
        re, im, spikes = lava_rf_step(re, im, a_re, a_im, cos, sin, vth)
        np.testing.assert_array_equal(n.reg("re")[0], re, err_msg=f"re, step {step}")
        np.testing.assert_array_equal(n.reg("im")[0], im, err_msg=f"im, step {step}")
        np.testing.assert_array_equal(out["s_out?"][0], spikes, err_msg=f"step {step}")
        clips += int(np.sum(np.abs(re) == MAX - 1) + np.sum(np.abs(im) == MAX - 1))
        spikes_seen += int(spikes.sum())
    assert clips and spikes_seen


def test_rf_resonates_at_its_period():
    """Kicked once, the default rf (period 40 steps) fires once per turn."""
    n = neuron("rf")
    times = [t for t in range(400) if n.step(a_re=100000 if t == 0 else 0)["s_out?"][0, 0]]
    assert len(times) >= 3
    assert set(np.diff(times)) <= {39, 40, 41}


def _spike_times(n, steps, port="s_out", **inputs):
    return [t for t in range(steps) if n.step(**inputs)[port + "?"][0, 0]]


def test_alif_adapts():
    """Under a constant input the intervals between spikes grow (the threshold rises);
    a LIF with the same parameters fires regularly."""
    params = {"du": 4095, "dv": 410, "vth": 100}
    alif = _spike_times(neuron("alif", params={**params, "dth": 16, "th_step": 40}),
                        400, a_in=200)
    lif = _spike_times(neuron("lif", params=params), 400, a_in=200)
    gaps, lif_gaps = np.diff(alif), np.diff(lif)
    assert len(set(lif_gaps[1:])) == 1
    assert gaps[-1] > gaps[0] and gaps[-1] > lif_gaps[-1]


def test_izhikevich_regular_spiking():
    """With the regular-spiking defaults: silent at rest, tonic spiking at I = 10 that
    slows down (adaptation) and then keeps a steady rate."""
    n = neuron("izhikevich")
    assert _spike_times(n, 200, "spike", current=0) == []
    times = _spike_times(n, 1000, "spike", current=2560)
    gaps = np.diff(times)
    assert 5 <= len(times) <= 60, times
    assert gaps[0] < gaps[-1]
    assert max(gaps[-4:]) - min(gaps[-4:]) <= 1
    assert (n.reg("v") <= 7680).all()


def test_relay_and_gate():
    r = neuron("relay")
    assert r.step(x=5)["y"][0, 0] == 5 and not r.step()["y?"][0, 0]
    g = neuron("gate")
    assert not g.step(value=7)["out_value?"][0, 0]
    assert g.step(value=7, open=1)["out_value"][0, 0] == 7


def test_poisson_rate():
    """p = 0.02 per step: about 20 spikes in 1000 steps per neuron, independent seeds."""
    size = 200
    n = neuron("poisson", size=size, init={"seed": list(range(1, 2 * size, 2))})
    counts = sum(n.step()["spike?"][0].astype(int) for _ in range(1000))
    assert abs(counts.mean() - 20) < 1.5
    assert len(set(counts)) > 5              # the trains are not copies of each other

"""Independent Python models of the library's neuron models, written from the published
equations (Lava's lava/proc/lif/models.py and lava/proc/rf/models.py), not from the .uc
code nor the VM: numpy int64 arithmetic, Lava's rounding, wrap and clip written out."""
from __future__ import annotations

import numpy as np

MAX = 2 ** 23              # Lava's max_uv_val: 24-bit state


def _trunc_shift(x):
    """Lava's decay rounding: sign(x) * (|x| >> 12)."""
    return np.sign(x) * np.right_shift(np.abs(x), 12)


def lava_lif_step(u, v, a_in, du, dv, bias_mant, bias_exp, vth):
    """One step of PyLifModelBitAcc: (u, v, spikes), as Lava computes them."""
    decayed_curr = _trunc_shift(u * (4096 - (du + 1))) + np.left_shift(a_in, 6)
    wrapped = np.where(decayed_curr > MAX, decayed_curr - 2 * MAX, decayed_curr)
    wrapped = np.where(wrapped <= -MAX, decayed_curr + 2 * MAX, wrapped)
    u = wrapped
    bias = np.where(bias_exp >= 0, np.left_shift(bias_mant, np.maximum(bias_exp, 0)),
                    np.right_shift(bias_mant, np.maximum(-bias_exp, 0)))
    v = np.clip(_trunc_shift(v * (4096 - dv)) + u + bias, -MAX + 1, MAX - 1)
    spikes = v > np.left_shift(vth, 6)
    v = np.where(spikes, 0, v)
    return u, v, spikes


def lava_rf_step(re, im, a_re, a_im, cos, sin, vth):
    """One step of PyRFModelFixed with decay_bits = 12, state_exp = 0."""
    new_re = _trunc_shift(cos * re) - _trunc_shift(sin * im) + a_re
    new_im = _trunc_shift(sin * re) + _trunc_shift(cos * im) + a_im
    new_re = np.clip(new_re, -MAX + 1, MAX - 1)
    new_im = np.clip(new_im, -MAX + 1, MAX - 1)
    spikes = (new_re >= vth) & (new_im >= 0) & (im < 0)
    return new_re, new_im, spikes

// rf.uc — a resonate-and-fire neuron (Izhikevich 2001) after Lava's fixed-point
// PyRFModelFixed (lava/proc/rf/models.py) with decay_bits = 12:
//
//     re[t] = clip(trunc(cos * re[t-1] / 2^12) - trunc(sin * im[t-1] / 2^12) + a_re)
//     im[t] = clip(trunc(sin * re[t-1] / 2^12) + trunc(cos * im[t-1] / 2^12) + a_im)
//     spike: re[t] >= vth and im[t] >= 0 and im[t-1] < 0   (the phase crosses zero)
//
//     include <rf.uc>        // `ucc new NAME --from rf` writes the whole neuron
//
// clip is to -(2^23 - 1) .. 2^23 - 1, applied once to the exact sum; cos and sin are the
// rotation's Q12 coefficients (1 - decay) * cos(2 pi / period) and (1 - decay) *
// sin(2 pi / period), 12-bit signed.  Tested against a model of those equations
// (tests/stdlib/test_models.py).

include <fixed.uc>

const RF_MIN = -8388607

// rf_real(re, im, a, cos, sin): the real part of this step.
inline fn rf_real(re, im, a, cos, sin) {
    return max(sat_add3(mul_trunc(re, cos, 12), mul_trunc(im, -sin, 12), a), RF_MIN)
}

// rf_imag(re, im, a, cos, sin): the imaginary part of this step (re, im of the last).
inline fn rf_imag(re, im, a, cos, sin) {
    return max(sat_add3(mul_trunc(re, sin, 12), mul_trunc(im, cos, 12), a), RF_MIN)
}

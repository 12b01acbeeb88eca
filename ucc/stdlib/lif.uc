// lif.uc — Loihi's current-based leaky integrate-and-fire neuron (CUBA LIF), bit-exact
// with Lava's bit-accurate model PyLifModelBitAcc (lava/proc/lif/models.py):
//
//     u[t] = wrap24(trunc(u[t-1] * (4095 - du) / 2^12) + (a_in[t] << 6))
//     v[t] = clip(trunc(v[t-1] * (4096 - dv) / 2^12) + u[t] + bias, -(2^23-1), 2^23-1)
//     bias = bias_mant << bias_exp          spike: v[t] > vth << 6, then v[t] = 0
//
//     include <lif.uc>       // `ucc new NAME --from lif` writes the whole neuron
//
// du, dv are 12-bit (0..4095; the current's decay adds Loihi's offset of 1, so
// du = 4095 clears u and du = 0 still decays by 1/4096); bias_mant is 13-bit signed,
// bias_exp 0..7, vth 17-bit unsigned; trunc rounds toward zero; the input and the
// threshold are aligned to the 24-bit state by << 6.
//
// The current register holds -u, not u.  Lava wraps u into -2^23+1 .. 2^23 (not the
// two's-complement -2^23 .. 2^23-1): -u then takes exactly the 24-bit register's
// values, its wrap-around is mod_add's, and no value of u is lost.  Read u as -u_neg.
// Tested bit for bit against a model written from Lava's equations
// (tests/stdlib/test_lif.py).

include <fixed.uc>

const LIF_V_MIN = -8388607       // v is clipped to -(2^23 - 1) .. 2^23 - 1

// lif_current(u_neg, a, du): -u of this step from -u of the last and the input a.
inline fn lif_current(u_neg, a, du) {
    return mod_add(mul_trunc(u_neg, 4095 - du, 12), -(a << 6))
}

// lif_voltage(v, u_neg, bias, dv): v of this step (before the spike test), from v of
// the last step, -u of this step and the scaled bias; one clip of the exact sum.
inline fn lif_voltage(v, u_neg, bias, dv) {
    let d = mul_trunc(v, 4096 - dv, 12)
    let s = 0
    if (d ^ bias) < 0 {
        s = sat_sub(sat_add(d, bias), u_neg)   // lint: allow W0401 (d + bias fits: one clip)
    } else {
        s = sat_add(sat_sub(d, u_neg), bias)   // lint: allow W0401 (d + u fits, or one sign)
    }
    return max(s, LIF_V_MIN)
}

// lif_bias(mant, exp): bias_mant << bias_exp (exp 0..7).
inline fn lif_bias(mant, exp) {
    return mant << exp
}

// lif_threshold(vth): the threshold aligned to the state, vth << 6.
inline fn lif_threshold(vth) {
    return vth << 6
}

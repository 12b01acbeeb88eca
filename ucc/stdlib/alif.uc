// alif.uc — an adaptive LIF: Loihi's CUBA LIF (lif.uc, bit-exact with Lava) with a
// threshold that rises at every spike and decays back:
//
//     theta[t] = trunc(theta[t-1] * (4096 - dth) / 2^12)     (+ th_step << 6 at a spike)
//     spike:   v[t] > (vth << 6) + theta[t-1]
//
//     include <alif.uc>      // `ucc new NAME --from alif` writes the whole neuron
//
// dth is a 12-bit decay like dv; theta and th_step are on the voltage's scale (theta is
// the 24-bit offset, th_step is aligned by << 6 like vth).  This is ucc's model, not a
// Lava process (Lava's ATRLIF adds refractoriness and other units).

include <lif.uc>

// alif_theta(theta, dth): the decayed threshold offset.
inline fn alif_theta(theta, dth) {
    return mul_trunc(theta, 4096 - dth, 12)
}

// alif_fires(v, vth, theta): whether v crosses the adapted threshold.
inline fn alif_fires(v, vth, theta) {
    return v > sat_add(lif_threshold(vth), theta)     // lint: allow W0401 (at most max)
}

// alif_raise(theta, step): the offset after a spike, saturating.
inline fn alif_raise(theta, step) {
    return sat_add(theta, step << 6)      // lint: allow W0401 (saturates at the top)
}

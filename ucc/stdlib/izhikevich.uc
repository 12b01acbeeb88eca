// izhikevich.uc — the Izhikevich (2003) neuron in fixed point:
//
//     v' = 0.04 v^2 + 5 v + 140 - u + I        u' = a (b v - u)        (ms, mV)
//     if v >= 30 mV: v = c, u = u + d
//
//     include <izhikevich.uc>  // `ucc new NAME --from izhikevich` writes the whole neuron
//
// v, u, c, d and the input I are Q8 (256 = 1 mV); a and b are Q12 (a = 0.02 is
// fx(0.02, 12) = 82).  One time step is 1 ms, v taken in two half steps of 0.5 ms (as
// in Izhikevich's own code), u in one; every product rounds to nearest.  v is held in
// IZ_V_MIN .. IZ_V_PEAK after each half step, which keeps v^2 inside the 24-bit state
// (the peak is where the spike is cut anyway), and u in IZ_U_MIN .. IZ_U_MAX.

const IZ_V_PEAK = 7680          // 30 mV
const IZ_V_MIN = -30720         // -120 mV
const IZ_140 = 35840            // 140 in Q8
const IZ_U_MIN = -32768         // u is held in -128 .. 128 (Q8)
const IZ_U_MAX = 32767

// iz_half(v, u, i): v after half a millisecond.
inline fn iz_half(v, u, i) {
    let dv = mulshr(mulshr(v, v, 8), fx(0.04, 12), 12) + 5 * v + IZ_140 - u + i
    return min(max(v + shr_round(dv, 1), IZ_V_MIN), IZ_V_PEAK)
}

// iz_recovery(v, u, a, b): u after one millisecond (from v at its start).
inline fn iz_recovery(v, u, a, b) {
    return min(max(u + mulshr(a, mulshr(b, v, 12) - u, 12), IZ_U_MIN), IZ_U_MAX)
}

// iz_jump(u, d): u after a spike.
inline fn iz_jump(u, d) {
    return min(u + d, IZ_U_MAX)
}

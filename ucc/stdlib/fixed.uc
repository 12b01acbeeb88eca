// fixed.uc — fixed-point helpers for .uc programs (Q12: 4096 = 1.0).
//
//     include <fixed.uc>            // the standard library (docs/stdlib.md)
//
// The ISA has no division, no floating point and no transcendental functions, so
// programs build them from + - * and shifts, with the rounding of every step chosen
// explicitly (mulshr / shr_round round to nearest).  Everything here is an inline fn:
// it is expanded at each call, its parameters and lets are temporaries of the caller.
// Tested numerically in tests/frontend/test_fixed.py (straight-line ISA evaluation)
// and tests/stdlib/.

const Q12_ONE = 4096
const Q12_TWO = 8192

// clamp(v, lo, hi): v limited to [lo, hi] (lo <= hi); two instructions when lo and hi
// are registers, constant bounds are materialised first.
inline fn clamp(v, lo, hi) {
    return min(max(v, lo), hi)
}

// recip12(b): 1/b in Q12, for b in Q12 with 2048 <= b <= 8192 (0.5 <= b <= 2.0).
//
// Newton–Raphson for f(y) = 1/y - b:  y <- y * (2 - b*y).  The relative error
// e = 1 - b*y squares at each step (e' = e^2).  The first guess is the line
//     y0 = k * (5/2 - b),  k = 32/41
// which is exact at neither end but balances the error over [0.5, 2]:
// |e0| <= 9/41 ~ 0.22, so e1 <= 0.048, e2 <= 2.3e-3, e3 <= 5.4e-6 — three unrolled
// steps reach the Q12 resolution; every product is rounded to nearest (mulshr).
//
// Accuracy (exhaustive over every b in 2048..8192, against round(2^24 / b)):
// at most 1 LSB (1/4096 ~ 2.4e-4) of error; exact for 4863 of the 6145 values,
// -1 LSB for 571 and +1 LSB for 711.  17 words, 3 temporary registers.
inline fn recip12(b) {
    let y = fx(1.951219512195122, 12) - mulshr(b, fx(0.780487804878049, 12), 12)
    y = mulshr(y, Q12_TWO - mulshr(b, y, 12), 12)
    y = mulshr(y, Q12_TWO - mulshr(b, y, 12), 12)
    y = mulshr(y, Q12_TWO - mulshr(b, y, 12), 12)
    return y
}

// div12(a, b): a / b in Q12 via recip12 (same domain for b); error at most
// |a| / 4096 LSB (from recip12) plus 1/2 LSB (the final rounding).
inline fn div12(a, b) {
    return mulshr(a, recip12(b), 12)
}

// The paper's small-angle approximations on [-0.418, 0.418] rad (x in Q12 radians):
//     sin x ~ 0.98214 x          cos x ~ 1 - 0.00012052 * 4096 * x^2 (x in Q12)
inline fn sin12(x) {
    return mulshr(x, fx(0.98214, 12), 12)
}

inline fn cos12(x) {
    return Q12_ONE - mulshr(mulshr(x, x, 12), fx(0.49365, 12), 12)
}

// recip12n(b): 1/b in Q12 for any b in Q12 with 3 <= b <= 2^23 - 1 (b >= 3 keeps
// 2^24 / b inside the 24-bit state).  b is normalised into recip12's domain by
// powers of two (an unrolled binary search of forward branches, rounding shifts):
//     m = b * 2^k  with 2048 <= m <= 8192,   1/b = recip12(m) * 2^k
// then the result is shifted back (left: exact, right: rounded to nearest).
// Accuracy (measured; tests/frontend/test_fixed.py): for 3 <= b <= 4096 (result >= 1.0)
// the relative error is at most 2.1e-4 (recip12's 1 LSB, scaled up by the left shift);
// for b > 4096 (result < 1.0) the error is at most 1 LSB.
// 57 words: use recip12 when the denominator's range is known.
inline fn recip12n(b) {
    let m = b
    let k = 0
    if m < 16 { m = m << 8; k = k + 8 }
    if m < 256 { m = m << 4; k = k + 4 }
    if m < 1024 { m = m << 2; k = k + 2 }
    if m < 2048 { m = m << 1; k = k + 1 }
    if m >= 1048576 { m = shr_round(m, 8); k = k - 8 }
    if m >= 65536 { m = shr_round(m, 4); k = k - 4 }
    if m >= 16384 { m = shr_round(m, 2); k = k - 2 }
    if m >= 8192 { m = shr_round(m, 1); k = k - 1 }
    let y = recip12(m)
    if k >= 0 {
        y = y << k
    } else {
        y = shr_round(y, -k)
    }
    return y
}

// mul12(a, b): a * b / 4096 rounded to nearest (ties toward +inf), saturating: the
// product of two Q12 numbers.  One mulshr.
inline fn mul12(a, b) {
    return mulshr(a, b, 12)
}

// mul_trunc(a, b, n): a * b / 2^n rounded toward zero (n a constant, 1..23): the
// rounding of Loihi's decays.  Exact whenever |a * b / 2^n| < 2^23, so always for a
// decay factor 0 <= b <= 2^n.  The floor of the exact product (mulsh), plus one where
// the product is negative and not a multiple of 2^n (its low n bits, from mod_mul).
inline fn mul_trunc(a, b, n) {
    let y = mulsh(a, b, n)
    if y < 0 && zext(mod_mul(a, b), n) != 0 {
        y = sat_add(y, 1)
    }
    return y
}

// sat_add3(a, b, c): a + b + c clipped once to the state range, as if the sum were
// formed exactly.  (Two saturating adds in a row can differ: sat_add(sat_add(a, b), c)
// loses what a + b overshot.)  The pair with opposite signs is added first: its sum
// always fits, so only the last add can saturate.
inline fn sat_add3(a, b, c) {
    let s = 0
    if (a ^ b) < 0 {
        s = sat_add(sat_add(a, b), c)      // lint: allow W0401 (a + b fits)
    } else {
        s = sat_add(sat_add(a, c), b)      // lint: allow W0401 (a + c fits, or one sign)
    }
    return s
}

// sat_bits(v, n): v saturated to the signed n-bit range -2^(n-1)..2^(n-1)-1 (n a
// constant, 1..24).
inline fn sat_bits(v, n) {
    return min(max(v, -(1 << (n - 1))), (1 << (n - 1)) - 1)
}

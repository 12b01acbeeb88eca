// ratio.uc: q = num / den without a division instruction.
//
// The ISA has no division (nor does Loihi 2's), so the quotient is built the way the
// paper builds it: a reciprocal by Newton's method, then a fixed-point multiply.
// Fixed point Q12: 4096 = 1.0.  The denominator is normalised to [0.5, 1.0].
//
//   x0      = 48/17 - 32/17 * d         linear first guess for 1/d (error <= 1/17)
//   x(k+1)  = x(k) * (2 - d * x(k))      Newton: the error squares each step
//   q       = num * x                    rounded to nearest at every step
//
// (the library's fixed.uc packages the same method as recip12 / div12, with a first
// guess balanced over [0.5, 2.0]; this file spells it out.)

include <fixed.uc>              // clamp

neuron ratio

in  num: -4096..4096            // numerator, Q12
in  den: 2048..4096             // denominator in [0.5, 1.0], Q12
out q                           // num / den, Q12

state last: -8192..8192 = 0     // the last quotient, |num / den| <= 2.0 (a probe reads it)

const ONE = fx(1.0, 12)
const GUESS_A = fx(2.8235294117647, 12)    // 48/17
const GUESS_B = fx(1.8823529411765, 12)    // 32/17

// one Newton step for 1/d: x * (2 - d*x), every product rounded to nearest
inline fn newton(x, d) {
    let e = 2 * ONE - mulshr(d, x, 12)
    return mulshr(x, e, 12)
}

let d = den
let x = GUESS_A - mulshr(GUESS_B, d, 12)
x = newton(x, d)
x = newton(x, d)
x = newton(x, d)
// interval analysis cannot see that x converged (it tracks no correlation between x
// and d), so bound the result to what the maths promises and lint can check it
last = clamp(mulshr(num, x, 12), -8192, 8192)
send(q, last)
end

// xorshift.uc — a 24-bit xorshift generator (Marsaglia 2003), better than the LCG:
//   x ^= x << 5;  x ^= x >> 9;  x ^= x << 11       (on the 24 bits of the register)
//
//     include <xorshift.uc>
//
// Period 2^24 - 1: every nonzero 24-bit pattern once (the state must not be 0, which
// maps to itself); every bit is equally good.  The triple (5, 9, 11) is one of those
// whose transition matrix over GF(2) has order 2^24 - 1 (tests/stdlib/test_random.py).
// The register holds the 24 bits as a signed value; the shifts are built so that no
// instruction can overflow: a left shift of the low bits that survive
// (sext(x, 24 - a) << a), a logical right shift (zext(shr_floor(x, b), 24 - b)).
// 9 words, 9 cycles.

inline fn xorshift24(x) {
    let y = x ^ (sext(x, 19) << 5)
    y = y ^ zext(shr_floor(y, 9), 15)
    return y ^ (sext(y, 13) << 11)
}

// uniform23(x): the low 23 bits of a generator's state, 0..2^23-1: a uniform draw for
// bernoulli() (spikes.uc) or a range.
inline fn uniform23(x) {
    return zext(x, 23)
}

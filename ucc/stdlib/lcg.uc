// lcg.uc — the cc65 linear congruential generator used by the paper:
//   X = (65793 * X + 4282663) mod 2^23        (65793 = 2^16 + 2^8 + 1)
//
//     include <lcg.uc>
//
// Period 2^23 over the states 0..2^23-1; the low bits are weak (bit k repeats every
// 2^(k+1) steps), so use the high bits (compare the whole state, or shr_floor it).
// Intended modular arithmetic: mod_mul / mod_add never count an overflow event.
const LCG_A = 65793
const LCG_C = 4282663

inline fn lcg_next(x) {
    return zext(mod_add(mod_mul(x, LCG_A), LCG_C), 23)
}

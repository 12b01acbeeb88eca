// The cc65 linear congruential generator used by the paper:
//   X = (65793 * X + 4282663) mod 2^23        (65793 = 2^16 + 2^8 + 1)
// Intended modular arithmetic: mod_mul / mod_add never count an overflow event.
const LCG_A = 65793
const LCG_C = 4282663

inline fn lcg_next(x) {
    return zext(mod_add(mod_mul(x, LCG_A), LCG_C), 23)
}

// helpers for ok_include.uc: only const, inline fn and include are allowed here
const TWO = 2
inline fn twice(v) {
    return v * TWO
}

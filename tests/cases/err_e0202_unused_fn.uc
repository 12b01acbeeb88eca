// an inline fn that is never called is still checked for unknown names
state x: i24
inline fn unused(v) {
    let t = v + offst            // error[E0202] col=17
    return t
}
x = x + 1

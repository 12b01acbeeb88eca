state x: i24
inline fn f(a, b) {
    return a + b
}
x = f(x)             // error[E0207] col=5

state x: i24
inline fn f(v) {
    return f(v) + 1      // error[E0206] col=12
}
x = f(x)

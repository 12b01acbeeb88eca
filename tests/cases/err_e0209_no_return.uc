state x: i24
inline fn bump() {
    x = x + 1
}
x = bump()       // error[E0209] col=5

state x: i24
inline fn ping(v) {
    return pong(v)
}
inline fn pong(v) {
    return ping(v)           // error[E0206] col=12
}
x = ping(x)

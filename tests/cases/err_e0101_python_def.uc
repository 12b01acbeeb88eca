def twice(a) {           // error[E0101] col=1 note="'inline fn name(a, b)"
    return a + a
}

inline fn twice(a) {
    retrun a + a         // error[E0201] col=5 note="did you mean 'return'?"
}

inlne fn twice(a) {      // error[E0101] col=1 note="did you mean 'inline'?"
    return a + a
}

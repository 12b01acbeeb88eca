state v: i24
iff v > 1000 {           // error[E0101] col=1 note="did you mean 'if'?"
    v = 0
}

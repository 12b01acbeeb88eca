state v: i24
if v > 1 {
    v = 0
} esle {                 // error[E0101] col=3 note="did you mean 'else'?"
    v = 1
}

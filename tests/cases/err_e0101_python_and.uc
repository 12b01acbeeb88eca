state v: i24
if v > 1 and v < 3 {     // error[E0101] col=10 note="write '&&' for 'and'"
    v = 0
}

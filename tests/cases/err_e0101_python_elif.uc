state v: i24
if v > 1 {
    v = 0
} elif v > 2 {           // error[E0101] col=3 note="write 'else if'"
    v = 1
}

state x: i24
if x = 1 {   // error[E0101] col=6
    x = 2
}

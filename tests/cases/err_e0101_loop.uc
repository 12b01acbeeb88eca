state x: i24
while x > 0 {        // error[E0101] col=1
    x = x - 1
}

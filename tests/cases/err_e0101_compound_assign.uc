state x: i24
x += 1               // error[E0101] col=3

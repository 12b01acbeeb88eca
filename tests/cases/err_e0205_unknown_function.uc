state x: i24
x = clmap(x, 0, 1)   // error[E0205] col=5

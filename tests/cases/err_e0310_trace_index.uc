state x: i24
trace(x, 1)          // error[E0310] col=7

state x: i24
trace 0, x           // error[E0405] col=7

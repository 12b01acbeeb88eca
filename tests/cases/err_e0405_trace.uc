state x: i24
trace(4, x)      // error[E0405] col=7

state x: i24
x = x * 0.5      // error[E0502] col=9

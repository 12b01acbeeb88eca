state x: i24
min(x, 1)        // error[E0212] col=1

state x: i24
x = 1 $ 2    // error[E0102] col=7

state x: i24
ad x, x, x   // error[E0201] col=1

state x: i24
x = x / 3        // error[E0501] col=7
x = x % 4        // error[E0501] col=7

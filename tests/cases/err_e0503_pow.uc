state x: i24
x = pow(x, 2)        // error[E0503] col=5
x = exp(x)           // error[E0503] col=5

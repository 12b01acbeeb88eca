state x: i24
x = sin(x)       // error[E0503] col=5
x = sqrt(x)      // error[E0503] col=5

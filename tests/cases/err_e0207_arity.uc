state x: i24
x = min(x)       // error[E0207] col=5

state x: i24
out spike
x = spike + 1    // error[E0208] col=5

in a
state x: i24
send(a, x)           // error[E0301] col=6
send a, x            // error[E0301] col=6

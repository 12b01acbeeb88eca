state x: i24
mov x            // error[E0303] col=1

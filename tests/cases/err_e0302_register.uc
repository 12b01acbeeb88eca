state x: i24
mov x, r16           // error[E0302] col=8
x = r31 + 1          // error[E0302] col=5

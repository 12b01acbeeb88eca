state x: i24
addi x, x, 70000 // error[E0302] col=12
x = x << 40      // error[E0302] col=10

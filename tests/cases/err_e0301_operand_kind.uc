state x: i24
in a
add x, x, 5      // error[E0301] col=11
addi x, a, 1     // error[E0301] col=9

state x: i24
top:
    addi x, x, -1
    bnz x, top       // error[E0306] col=5

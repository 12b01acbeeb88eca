state x: i24
x = 0x1G     // error[E0107] col=5

const BIG = 1 << 30     // error[E0307] col=13
state x: i24
x = 99999999999      // error[E0307] col=5

// A bad initial value does not hide the errors of the code that uses the register.
state x: 0..10 = 99      // error[E0308] col=18
state t: i99             // error[E0309] col=10
ldi x, 100000000         // error[E0302] col=8
t = x + 1
addi t, t, 99999         // error[E0302] col=12

state x: i24
const C = x + 1          // error[E0310] col=11
x = mulshr(x, x, x)      // error[E0310] col=18

state x: i24
x = 1
/* this comment is never closed   // error[E0106] col=1

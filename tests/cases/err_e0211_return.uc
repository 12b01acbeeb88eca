state x: i24
x = 1
return x         // error[E0211] col=1

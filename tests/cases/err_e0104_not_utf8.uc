state x: i24
// the next line has a Latin-1 byte
x = 1 // café  error[E0104] col=13

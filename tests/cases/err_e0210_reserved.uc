state x: i24
let add = x + 1  // error[E0210] col=5

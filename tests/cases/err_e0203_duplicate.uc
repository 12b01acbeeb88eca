state x: i24
state x: i24     // error[E0203] col=7

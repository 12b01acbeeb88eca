in action
state x: i24
rdin x, acton        // error[E0202] col=9

parm gain: 0..100 = 1    // error[E0101] col=1 note="did you mean 'param'?"

out o
stat v: 0..10 = 0        // error[E0101] col=1 note="did you mean 'state'?"

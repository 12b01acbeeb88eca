state s: 0..10 = 11     // error[E0308] col=18
state t: 5..9            // error[E0308] col=1

state s: i25            // error[E0309] col=10
state t: 9..3            // error[E0309] col=10

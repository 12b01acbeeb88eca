param gain: i24 = 3
gain = 4         // error[E0204] col=1

state speed: i24
speed = sped + 1   // error[E0202] col=9

in a1
in a2
in a3
in a4
in a5
in a6
in a7
in a8
in a9        // error[E0403] col=1

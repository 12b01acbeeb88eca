state v: i24
if v > 1:                // error[E0101] col=9 note="write '{' here"
    v = 0

state v: i24
if not v {               // error[E0101] col=4 note="write '!' for 'not'"
    v = 1
}

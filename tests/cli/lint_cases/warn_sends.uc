// Two sends on one port on one path; sends on different paths are fine.
in  a: -10..10
out o
out p
send(o, a)
if a > 0 {
    send(o, 1)                   // warning[W0601]
    send(p, 1)
} else {
    send(p, 2)
}
end

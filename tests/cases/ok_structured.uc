// Structured code: let, assignment, if / else if / else, comparisons as values,
// && || ! lowered to branches, builtins, send and trace.
neuron structured
in  drive: -1000..1000
in  inhibit
out fire
state v: i24 = 0
state count: 0..1000 = 0
state flag: 0..1 = 0
param thr: i24 = 100
const LEAK = 3

let d = drive + inhibit
v = v - shr_round(v, LEAK) + d
flag = v > thr && count < 1000
if v > thr || !(d != 0) {
    send(fire, v)
    v = 0
    count = sat_add(count, 1)
} else if v < -thr {
    v = max(v, -thr)
} else {
    v = clamp3(v)
}
trace(1, min(abs(v), 63))
count = mod_add(count, zext(d, 4))
v = mulsh(v, 4000, 12) + sext(d, 8)

inline fn clamp3(a) {
    return min(max(a, -3), 3)
}

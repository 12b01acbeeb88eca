// Saturating and wrapping arithmetic on one value.
in  a: -1000..1000
out o
out p
out q
let s = sat_add(a, 5)
let t = s - 1                    // warning[W0402]
let u = a + 1
let v = sat_sub(u, 2)            // warning[W0402]
let w = sat_add(s, 1)
send(o, t)
send(p, v)
send(q, w)
end

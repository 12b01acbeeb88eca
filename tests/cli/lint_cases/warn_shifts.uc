// Right shifts: unrounded on a possibly negative value; by the state width or more.
in  a: -100..100
in  p: 0..100
out o
out o2
let x = a >> 2                   // warning[W0301]
let y = p >> 2
let z = shr_floor(a, 2)
let w = shr_round(a, 2)
let v = z << 24                  // warning[W0302] warning[W0401]
send(o, x + y + z + w)
send(o2, v)
end

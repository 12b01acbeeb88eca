// Lint examples: every line marked W... gets that warning.
neuron warn_lint

in  x: -1000..1000
in  unused_in                   // W0101
out o
state acc: -4096..4096 = 0
state never: i24 = 0            // W0102
param gain: 0..8 = 2

acc = acc + x                   // W0401: -5096..5096 exceeds acc's range
let h = x >> 2                  // W0301: x may be negative
let s = sat_add(h, gain)
let w = s + 1                   // W0402: a wrapping add of a saturated value
send(o, w)
send(o, acc)                    // W0601: o sent twice
end

// gate.uc: lets a value through only while a gate input is open: it sends `value` on
// `out_value` in the steps where a spike arrives on `open` (and `value` is not zero).
//
//   ucc compile gate.uc --emit listing  compile and show every word
//   ucc lint gate.uc                    warnings a careful author wants

neuron gate

in  value                       // the value to pass
in  open: 0..127                // the gate: a spike here opens it for this step
out out_value                   // the value, while the gate is open

let v = value
if open > 0 && v != 0 {
    send(out_value, v)
}
end

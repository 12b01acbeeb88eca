// relay.uc: passes on what it receives: every step in which its input is not zero, it
// sends the input's value (a graded spike) one step later.
//
//   ucc compile relay.uc --emit listing  compile and show every word
//   ucc lint relay.uc                    warnings a careful author wants

neuron relay

in  x                           // this step's weighted sum
out y                           // the same value, as a graded spike

let v = x
if v != 0 {
    send(y, v)
}
end

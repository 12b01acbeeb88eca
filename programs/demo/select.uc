// select.uc: one neuron of a one-hot layer that remembers the current state.
// A spike on `sel` (a state number 1..N) is stored; when gated, the neuron whose `idx`
// equals the stored state sends payload 1.

neuron select

in  sel                         // the current state number (1..N), when it changes
in  gate: 0..127                // gate: send the one-hot spike now
out s                           // payload 1 on the active neuron

state cur: i24 = 0              // the stored state number
param idx: i24 = 0              // this neuron's state number (net.yaml: "i + 1")

if sel != 0 {
    cur = sel
}
if gate > 0 && cur == idx {
    send(s, 1)
}
end

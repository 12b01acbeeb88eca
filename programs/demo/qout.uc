// qout.uc: an output neuron behind a plastic Q-table (like the paper's Op).
//
// `q` is the weighted sum of the one-hot spikes (the Q-value of the active state).
// When gated on `set`, the neuron stores `dy` in post-synaptic trace y1 (it persists);
// a spike on `clear` sets y1 back to 0.  The learning rules dt = 2*u0*y1 - u0*t and
// dw = 2^-1*x0*t add y1 to the weight of every synapse whose pre-synaptic neuron's
// spike arrives while y1 is set.

neuron qout

in  q                           // Q-value input (through the plastic connection)
in  dy                          // the weight change for the next update
in  set: 0..127                 // gate: take dy into trace y1
in  clear: 0..127               // gate: y1 = 0
out q_out                       // the Q-value, forwarded

state last_q: i24 = 0           // the last Q-value read

if q != 0 {
    last_q = q
    send(q_out, q)
}
if set > 0 {
    trace(1, dy)
}
if clear > 0 {
    trace(1, 0)
}
end

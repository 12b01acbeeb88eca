// relay.uc: a relay neuron of the Q-learning circuit (S_t, S_t+1, A_R, A_t, O_R, ...).
//
// A relay holds one value.  When a spike arrives on `store`, it stores this step's
// `value`; when a spike arrives on `emit`, it sends the value it holds.  It emits
// before it stores, so a relay gated on both in one step passes the *old* value on
// and keeps the new one: a chain of relays is a shift register clocked by the gates.

neuron relay

in  value                       // the value to hold (graded spike payload)
in  store: 0..127               // gate: store `value` (a spike from a gate neuron)
in  emit: 0..127                // gate: emit the held value
out held_out                    // the held value, as a graded spike

state held: i24 = 0             // the value this relay holds

if emit > 0 {
    send(held_out, held)
}
if store > 0 {
    held = value
}
end

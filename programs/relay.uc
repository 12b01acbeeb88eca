// relay.uc: a gated relay neuron of the Q-learning circuit (S_t, S_t+1, A_R, A_t,
// Rw0, Rw1, alpha0, alpha1, O_R0, O_R1, O_t): a one-value memory clocked by the gates.
//
// When a spike arrives on `store`, the relay stores this step's `value`; when one
// arrives on `emit`, it sends the value it holds.  If both arrive in one step, the
// parameter `order` decides: 0 = store first (the relay passes the new value through,
// a one-step delay), 1 = emit first (it passes the old value on and keeps the new one:
// a chain of such relays is a shift register).

neuron relay

in  value                       // the value to hold (graded spike payload)
in  store: 0..127               // gate: store `value` (a spike from a gate neuron)
in  emit: 0..127                // gate: emit the held value
out held_out                    // the held value, as a graded spike

state held: i24 = 0             // the value this relay holds
param order: 0..1 = 1           // 1: emit, then store; 0: store, then emit

let v = held
if store > 0 {
    held = value
    if order == 0 {
        v = held
    }
}
if emit > 0 {
    send(held_out, v)
}

// Op — one neuron of the output layer: its plastic input from the one-hot layer is one
// row of the Q-table, so the accumulator is Q(s, a). It relays Q at its emit step and
// holds the learning engine's trace y1 between its trace step and the next emit.
//
// The paper's write (the default): at the trace step y1 = new - old arrives and becomes
// the trace, and the learning rules add it to the weight of the state that spikes next.
// The exact write (programs/qlearn-exact.yaml): the new value itself arrives, with a
// spike on `arm`; at the write step, when the state's current weight is on `q`, the
// trace becomes new - current, so the weight becomes exactly the new value.
neuron output

in  g_emit: 0..127
in  g_trace: 0..127
in  g_write: 0..127       // exact write only: the step the learning engine writes
in  q: -128..127          // Q(s, a) through the plastic Q-table connection
in  y: -128..127          // y1 = new - old (the paper), or the new value (exact write)
in  arm: 0..127           // exact write only: a new value arrived on y
out qout

state target: -128..127 = 0      // exact write: the value to write
state armed: 0..1 = 0            // exact write: a write is due

if g_emit != 0 {
    send(qout, q)
    trace(1, 0)          // no weight change while the state is being read
}
if g_trace != 0 {
    if arm != 0 {
        target = y
        armed = 1
    } else {
        trace(1, y)      // lint: allow W1604: |new - old| <= 34 (weight_trace.uc); exact write: 0
    }
}
if g_write != 0 && armed != 0 {
    trace(1, target - q)     // lint: allow W1604: the paper's limit, |new - q| <= 63 (learning.md)
    armed = 0
}

// Op — one neuron of the output layer: its plastic input from the one-hot layer is one
// row of the Q-table, so the accumulator is Q(s, a). It relays Q at its emit step and
// holds the learning engine's trace y1 between its trace step and the next emit.
neuron output

in  g_emit: 0..127
in  g_trace: 0..127
in  q: -128..127          // Q(s, a) through the plastic Q-table connection
in  y: -64..63            // y1 = new - old from the weight-update trace neuron
out qout

if g_emit != 0 {
    send(qout, q)
    trace(1, 0)          // no weight change while the state is being read
}
if g_trace != 0 {
    trace(1, y)
}

// wu.uc: a weight-update neuron (like the paper's Wu, much simplified): when gated it
// sends dy = target - q, clipped to the trace range, so that the paper's learning rules
// write `target` into the weight that produced q.

neuron wu

in  q: -128..127                // the current Q-value (an 8-bit weight times 1)
in  gate: 0..127                // gate: compute the update now
out dy_out                      // the update trace value y1 for the output neuron

param target: -128..127 = 0     // the value to write

if gate > 0 {
    send(dy_out, min(max(target - q, -64), 63))
}
end

// lcg.uc: a random state generator (the paper's cc65 LCG, X = 65793 X + 4282663 mod 2^23).
// When gated, it steps the LCG and sends a state number in 1..72 (0 means "no spike").

neuron lcg

in  gate: 0..127                // a spike from a gate neuron
out state_out                   // 1 + floor(72 X / 2^23)

state x: u23 = 1                // the LCG state (net.yaml seeds it per agent)

if gate > 0 {
    x = zext(mod_add(mod_mul(x, 65793), 4282663), 23)
    send(state_out, mulsh(x, 72, 23) + 1)
}
end

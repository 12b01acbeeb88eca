// lif.uc: Loihi's current-based leaky integrate-and-fire neuron, bit-exact with Lava's
// PyLifModelBitAcc (the equations are in the library's lif.uc; docs/stdlib.md).
//
//   ucc compile lif.uc --emit listing  compile and show every word
//   ucc lint lif.uc                    warnings a careful author wants

neuron lif
include <lif.uc>

in  a_in: -32768..32767         // synaptic input: this step's weighted sum (Lava: int16)
out s_out                       // a spike (payload 1) when v crosses the threshold

state u_neg: i24 = 0            // the current, negated (Lava's u = -u_neg)
state v: i24 = 0                // the membrane voltage (clipped to +-(2^23 - 1))
param du: 0..4095 = 0           // current decay (12 bits)
param dv: 0..4095 = 0           // voltage decay (12 bits)
param bias_mant: -4096..4095 = 0
param bias_exp: 0..7 = 0
param vth: 0..131071 = 10       // threshold, compared with v as vth << 6

u_neg = lif_current(u_neg, a_in, du)
v = lif_voltage(v, u_neg, lif_bias(bias_mant, bias_exp), dv)
if v > lif_threshold(vth) {
    send(s_out, 1)
    v = 0
}
end

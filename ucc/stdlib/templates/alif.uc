// alif.uc: an adaptive leaky integrate-and-fire neuron: Loihi's CUBA LIF whose
// threshold jumps at each spike and decays back (the library's alif.uc; docs/stdlib.md).
//
//   ucc compile alif.uc --emit listing  compile and show every word
//   ucc lint alif.uc                    warnings a careful author wants

neuron alif
include <alif.uc>

in  a_in: -32768..32767         // synaptic input: this step's weighted sum
out s_out                       // a spike (payload 1)

state u_neg: i24 = 0            // the current, negated (as in lif.uc)
state v: i24 = 0                // the membrane voltage
state theta: 0..8388607 = 0     // the threshold's adaptive offset
param du: 0..4095 = 0
param dv: 0..4095 = 0
param dth: 0..4095 = 64         // threshold decay (12 bits)
param th_step: 0..8191 = 4      // threshold rise per spike, aligned by << 6
param bias_mant: -4096..4095 = 0
param bias_exp: 0..7 = 0
param vth: 0..65535 = 10

u_neg = lif_current(u_neg, a_in, du)
v = lif_voltage(v, u_neg, lif_bias(bias_mant, bias_exp), dv)
let fire = alif_fires(v, vth, theta)
theta = alif_theta(theta, dth)
if fire {
    send(s_out, 1)
    v = 0
    theta = alif_raise(theta, th_step)
}
end

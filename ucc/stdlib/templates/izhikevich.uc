// izhikevich.uc: the Izhikevich neuron (v, u in Q8 mV; a, b in Q12), regular spiking
// by default (the library's izhikevich.uc; docs/stdlib.md).
//
//   ucc compile izhikevich.uc --emit listing  compile and show every word
//   ucc lint izhikevich.uc                    warnings a careful author wants

neuron izhikevich
include <izhikevich.uc>

in  current: -8192..8192        // input current I, Q8 (2560 = 10)
out spike                       // a spike (payload 1) when v reaches 30 mV

state v: -30720..7680 = -16640  // membrane potential, Q8 mV (-65 mV)
state u: -32768..32767 = -3328  // recovery variable, Q8 (b * v)
param a: 0..4096 = 82           // 0.02 in Q12
param b: 0..4096 = 819          // 0.2 in Q12
param c: -30720..0 = -16640     // reset potential, -65 mV in Q8
param d: 0..4096 = 2048         // recovery jump, 8 in Q8

let i = current
let v0 = v
v = iz_half(v, u, i)
v = iz_half(v, u, i)
u = iz_recovery(v0, u, a, b)
if v >= IZ_V_PEAK {
    send(spike, 1)
    v = c
    u = iz_jump(u, d)
}
end

// Ip — one neuron of the one-hot input layer: fires (payload 1) when the pole angle and
// angular velocity fall in this neuron's bin [th_lo, th_hi) x [om_lo, om_hi) (Q12).
neuron input

in  gate: 0..127
in  theta
in  omega
out s

param th_lo: i24 = 0
param th_hi: i24 = 0
param om_lo: i24 = 0
param om_hi: i24 = 0

if gate == 0 {
    end
}
let t = theta
let w = omega
if t >= th_lo && t < th_hi && w >= om_lo && w < om_hi {
    send(s, 1)
}

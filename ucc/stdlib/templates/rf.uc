// rf.uc: a resonate-and-fire neuron: a damped rotation of (re, im) driven by the
// input; it fires when the phase crosses zero with re above the threshold (the
// library's rf.uc, after Lava's PyRFModelFixed; docs/stdlib.md).
//
//   ucc compile rf.uc --emit listing  compile and show every word
//   ucc lint rf.uc                    warnings a careful author wants

neuron rf
include <rf.uc>

in  a_re: -65536..65535         // input to the real part
in  a_im: -65536..65535         // input to the imaginary part
out s_out                       // a spike (payload 1)

state re: i24 = 0
state im: i24 = 0
param cos: -4095..4095 = 3943   // Q12: 0.99 * cos(2 pi / 40)
param sin: -4095..4095 = 621    // Q12: 0.99 * sin(2 pi / 40)
param vth: 0..8388607 = 1024

let re1 = rf_real(re, im, a_re, cos, sin)
let im1 = rf_imag(re, im, a_im, cos, sin)
let fire = re1 >= vth && im1 >= 0 && im < 0
re = re1
im = im1
if fire {
    send(s_out, 1)
}
end

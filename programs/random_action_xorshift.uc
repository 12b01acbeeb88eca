// Ra with a better generator: random_action.uc with the LCG replaced by the 24-bit
// xorshift of the standard library (the paper's closing suggestion: a higher-quality
// generator for random action selection).  With probability epsilon it overrides the
// greedy choice with a random action (-1 = push left, +1 = push right).
neuron random_action_xorshift
include <xorshift.uc>

in  gate: 0..127
in  eps: 0..4096          // epsilon from the rate calculator, Q12; nothing on the first step
out action               // -1 or +1 when exploring; silent otherwise

state seed: i24 = 1      // nonzero; the network seeds each agent differently

if gate == 0 {
    end
}
let e = eps
seed = xorshift24(seed)
// 12 of the random bits, uniform on [0, 4096): explore when below epsilon
if (uniform23(seed) >> 11) < e {
    seed = xorshift24(seed)
    if uniform23(seed) >= 0x400000 {
        send(action, 1)
    } else {
        send(action, -1)
    }
}

// Ra — the random-action neuron: with probability epsilon it overrides the greedy
// choice with a random action (-1 = push left, +1 = push right).
neuron random_action
include <lcg.uc>

in  gate: 0..127
in  eps: 0..4096          // epsilon from the rate calculator, Q12; nothing on the first step
out action               // -1 or +1 when exploring; silent otherwise

state seed: u23 = 1      // the network seeds each agent differently

if gate == 0 {
    end
}
let e = eps
seed = lcg_next(seed)
// the top 12 of the 23 random bits, uniform on [0, 4096): explore when below epsilon
if (seed >> 11) < e {
    seed = lcg_next(seed)
    if seed >= 0x400000 {
        send(action, 1)
    } else {
        send(action, -1)
    }
}

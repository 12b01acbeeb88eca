// As — action selection: greedy on the two Q-values (their difference arrives on one
// accumulator, weights -1 and +1), ties broken at random, overridden by Ra.
neuron action_select
include <lcg.uc>

in  gate: 0..127
in  qdiff: -255..255     // Q(s, right) - Q(s, left)
in  override: -1..1      // -1 / +1 from the random-action neuron, or nothing
out action               // -1 = push left, +1 = push right

state seed: u23 = 1

if gate == 0 {
    end
}
let o = override
let d = qdiff
if o > 0 {
    send(action, 1)
} else if o < 0 {
    send(action, -1)
} else if d > 0 {
    send(action, 1)
} else if d < 0 {
    send(action, -1)
} else {
    seed = lcg_next(seed)
    if seed >= 0x400000 {
        send(action, 1)
    } else {
        send(action, -1)
    }
}

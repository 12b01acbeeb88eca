// As with a better generator: action_select.uc with its tie-breaking LCG replaced by
// the 24-bit xorshift of the standard library.  Greedy on the two Q-values (their
// difference arrives on one accumulator, weights -1 and +1), ties broken at random,
// overridden by Ra.
neuron action_select_xorshift
include <xorshift.uc>

in  gate: 0..127
in  qdiff: -255..255     // Q(s, right) - Q(s, left)
in  override: -1..1      // -1 / +1 from the random-action neuron, or nothing
out action               // -1 = push left, +1 = push right

state seed: i24 = 1      // nonzero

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
    seed = xorshift24(seed)
    if uniform23(seed) >= 0x400000 {
        send(action, 1)
    } else {
        send(action, -1)
    }
}

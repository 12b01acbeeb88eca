// Tg — the TD target r + gamma * max_a Q(s', a); only r after a failure.
// Silent when no reward arrived (a reset step), which also silences the update.
neuron td_target

in  gate: 0..127
in  q0: -128..127         // Q(s', left)
in  q1: -128..127         // Q(s', right)
in  reward: -8..8         // +8 or -8 (the relay's weight of 8 scales the +-1 reward)
out target

const GAMMA = fx(0.99, 12)       // 4055

if gate == 0 {
    end
}
let r = reward
if r == 0 {
    end
}
if r > 0 {
    send(target, r + mulshr(max(q0, q1), GAMMA, 12))
} else {
    send(target, r)
}

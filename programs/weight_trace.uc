// Wu — the weight-update trace, one neuron per action: clamps the new Q-value to
// [-127, 126], breaks a tie at the top (126/126 -> the taken action keeps 126, the other
// gets 125; a neuron knows it was updated when U + Q differs from its Q) and sends y1 = new - old to the output layer, whose learning rule writes it.
neuron weight_trace

in  gate: 0..127
in  v0: -256..256         // U0 + Q(s_t, left)
in  v1: -256..256         // U1 + Q(s_t, right)
in  qold: -128..127       // Q(s_t, a) for this neuron's action
out y
out arm                  // exact mode: 1 with every value sent on y
param me: -1..1 = -1
param exact: 0..1 = 0     // 1: send the new value itself (only when it changed)

const QMIN = -127
const QMAX = 126

inline fn clampq(v) {
    return min(max(v, QMIN), QMAX)
}

if gate == 0 {
    end
}
let n0 = clampq(v0)
let n1 = clampq(v1)
let mine = n1
if me < 0 {
    mine = n0
}
if n0 == QMAX && n1 == QMAX {
    // the neuron whose own value changed is the updated one: it keeps 126
    let mine_v = v1
    if me < 0 {
        mine_v = v0
    }
    mine = QMAX - 1
    if mine_v != qold {
        mine = QMAX
    }
}
if exact == 0 {
    send(y, mine - qold)         // the paper: y1 = new - old
} else if mine != qold {
    send(y, mine)                // the output layer writes it as it is (docs/qlearn.md)
    send(arm, 1)
}

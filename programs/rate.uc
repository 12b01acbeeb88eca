// Rc — the rate calculator of the paper (Methods, "Random Decision").
// Counts the episode score from the reward the CartPole neuron sends, derives
//   epsilon = alpha = max(0.1, min(1, 1 - log10((score + 1) / 25)))
// in Q12 (4096 = 1.0) without division or floating point, and inhibits the gating
// chain (at G2) once an episode reaches the stopping score.
// With from_last = 1 the score in the formula is the last finished episode's (set at
// each failure, 0 before the first), not the current one's so far; with
// early_stop = 0 training never halts (docs/reproduction.md measures both).
neuron rate

in  gate                 // nonzero: this neuron's step of the nine-step loop
in  reward: -1..1        // +1 balanced, -1 failed, nothing (0) on the first step
out eps                  // epsilon to the random-action neuron (Q12)
out alpha                // alpha to the alpha relay (Q12)
out halt                 // inhibits gate G2: training stops

state score: 0..1000 = 0
state turns: 0..8388607 = 0      // turns of the ring so far (read by the host at the end)
state last: 0..1000 = 0         // the score of the last finished episode
param stop_score: 0..1000 = 500
param from_last: 0..1 = 0        // 1: epsilon and alpha from `last`, not `score`
param early_stop: 0..1 = 1       // 0: never halt

const ONE = 4096                 // 1.0 in Q12
const EPS_MIN = fx(0.1, 12)      // 410
// log2(1 + f) on f in [0, 1), Q12, least-squares cubic (max error 0.0013)
const L3 = 630
const L2 = -2326
const L1 = 5790
const L0 = 5
const LOG10_2 = fx(0.30103, 12)          // 1233
const BIAS = fx(2.39794, 12)             // (1 + log10 25) in Q12 = 9822

if gate == 0 {
    end
}
if turns < 8388607 {
    turns = turns + 1
}
let r = reward
if r == 0 {
    end                          // reset step: no reward, no rates, no update
}
if r > 0 {
    score = min(score + 1, 1000)
}
if r < 0 {
    last = score
}
let v = score + 1
if from_last != 0 {
    v = last + 1
}
let e = ONE
if v >= 199 {
    e = EPS_MIN
} else if v > 25 {
    // v = 2^k * (1 + f): find k in 4..7 and the Q12 mantissa m = v << (12 - k)
    let k = 4
    let m = v << 8
    if v >= 128 {
        k = 7
        m = v << 5
    } else if v >= 64 {
        k = 6
        m = v << 6
    } else if v >= 32 {
        k = 5
        m = v << 7
    }
    let f = m - ONE
    let p = mulshr(L3, f, 12) + L2
    p = mulshr(p, f, 12) + L1
    p = mulshr(p, f, 12) + L0
    e = BIAS - mulshr((k << 12) + p, LOG10_2, 12)
    e = max(EPS_MIN, min(ONE, e))
}
send(eps, e)
send(alpha, e)
if r < 0 {
    score = 0
} else if early_stop != 0 && score >= stop_score {
    send(halt, 1)
}

// Up with stochastic rounding — the update calculator of qlearn-plus.yaml, one neuron
// per action:
//   U = alpha * (TD target - Q(s, a)) / 8, rounded up with the probability of its
//   fraction (floor of the product plus 15 uniform random bits, shifted by 12 + 3),
// for the action that was taken; 0 for the other.  Rounding to nearest has a dead zone
// (|alpha * TD / 8| < 1/2 never moves Q), which with small rewards stops learning;
// stochastic rounding moves Q by alpha * TD / 8 on average, however small.
neuron update_stochastic
include <xorshift.uc>

in  gate: 0..127
in  target: -136..136     // TD target from Tg
in  qold: -128..127       // Q(s_t, a) for this neuron's action, from O_t
in  alpha: 0..4096        // learning rate, Q12; nothing on a reset step
in  action: -1..1         // the action taken at s_t, -1 or +1
out du
param me: -1..1 = -1     // the action this neuron updates
state seed: i24 = 1      // nonzero; the network seeds each agent and neuron differently

if gate == 0 {
    end
}
let a = alpha
let u = 0
if a != 0 && action == me {
    seed = xorshift24(seed)
    u = shr_floor(a * (target - qold) + zext(seed, 15), 15)
}
send(du, u)

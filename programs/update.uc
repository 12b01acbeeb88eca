// Up — the update calculator, one neuron per action:
//   U = alpha * (TD target - Q(s, a)) / 8, rounded to nearest,
// for the action that was taken; 0 for the other. alpha is Q12, so the product is
// shifted by 12 + 3. Rounding to nearest is what lets the agent learn at all: with a
// floor shift the small negative errors never vanish.
neuron update

in  gate: 0..127
in  target: -136..136     // TD target from Tg
in  qold: -128..127       // Q(s_t, a) for this neuron's action, from O_t
in  alpha: 0..4096        // learning rate, Q12; nothing on a reset step
in  action: -1..1         // the action taken at s_t, -1 or +1
out du
param me: -1..1 = -1     // the action this neuron updates

if gate == 0 {
    end
}
let a = alpha
let u = 0
if a != 0 && action == me {
    u = mulshr(a, target - qold, 15)
}
send(du, u)

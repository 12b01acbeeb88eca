// episode.uc: the episode counter of the inference network.  It counts the steps of
// each CartPole episode from the rewards (+1 balanced, -1 failed, 0 a fresh start),
// ends an episode at a failure or at the time limit (CartPole-v0: 200 steps), and
// then tells the CartPole neuron to start over (a spike on its `restart` input).
// The host reads `episodes` and `total` after the run: mean score = total / episodes.

neuron episode

in  count: 0..127               // gate: this step's reward arrives
in  emit: 0..127                // gate: the step before CartPole runs
in  reward: -1..1
out restart

state steps: 0..1000 = 0        // steps of the current episode so far
state episodes: 0..2000000 = 0  // finished (and counted) episodes
state total: 0..2000000 = 0     // the sum of their scores (stops counting near 2e6)
state pending: 0..1 = 0         // a time-limit restart is due
param limit: 1..1000 = 200      // the time limit of an episode

if count > 0 {
    let r = reward
    if r != 0 {
        steps = min(steps + 1, 1000)
        if r < 0 || steps >= limit {
            if total <= 2000000 - 1000 {
                episodes = min(episodes + 1, 2000000)
                total = total + steps
            }
            if r > 0 {
                pending = 1             // truncated: CartPole must start over
            }
            steps = 0
        }
    }
}
if emit > 0 && pending != 0 {
    send(restart, 1)
    pending = 0
}

// poisson.uc: a Poisson spike source: a spike (payload 1) in each step with probability
// p / 2^23, from a xorshift generator (the library's spikes.uc; docs/stdlib.md).
// Give each neuron its own seed (any nonzero value) for independent trains.
//
//   ucc compile poisson.uc --emit listing  compile and show every word
//   ucc lint poisson.uc                    warnings a careful author wants

neuron poisson
include <spikes.uc>

out spike                       // the spike train

state seed: i24 = 1             // the generator's state: never 0
param p: 0..8388607 = 167772    // fx(0.02, 23): 20 Hz with 1 ms steps

seed = xorshift24(seed)
if bernoulli(seed, p) {
    send(spike, 1)
}
end

// spikes.uc — random spike sources: Bernoulli and Poisson.
//
//     include <spikes.uc>
//
// A probability is a Q23 number: p = fx(prob, 23), 0 (never) .. 2^23 - 1 (always but
// one chance in 2^23).  A Poisson spike train of rate r spikes per step is, in discrete
// time, a Bernoulli trial per step with p = r (for r << 1: at most one spike a step),
// e.g. 20 Hz with 1 ms steps: p = fx(0.02, 23).  `ucc new NAME --from poisson` starts
// a source neuron.

include <xorshift.uc>

// bernoulli(r, p): 1 with probability p / 2^23, else 0, for r a uniform draw (the
// state of xorshift24 or lcg_next: its low 23 bits are compared).
inline fn bernoulli(r, p) {
    return zext(r, 23) < p
}

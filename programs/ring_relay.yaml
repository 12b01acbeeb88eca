# ring_relay.yaml: the synfire gating chain of the paper (nine gate neurons G0..G8 in a
# ring) driving a ring of nine relay neurons.  Gate k gates relay k: the relay emits the
# value it holds and stores the value its predecessor emitted one step earlier, so each
# turn of the ring shifts the held values one relay onward (relay 0 takes relay 8's).
#
#   ucc run programs/ring_relay.yaml --updates 10 --agents 4 --probe R.held
description: nine gates in a ring, gating nine relays
steps: 90
seed: 1

populations:
  G:
    program: gate.uc        # lint: allow W1605: inhibit: nothing halts this ring
    size: 9
    init:
      kick: [1, 0, 0, 0, 0, 0, 0, 0, 0]   # G0 starts the ring
  R:
    program: relay.uc
    size: 9
    init:
      held: "seed * 100 + i"               # agent k (seed S+k) starts with 100(S+k)+i

connections:
  - {from: G.fire, to: G.prev, type: ring, weight: 1}        # G_k -> G_k+1, G8 -> G0
  - {from: G.fire, to: R.emit, type: one_to_one, weight: 1}
  - {from: G.fire, to: R.store, type: one_to_one, weight: 1}
  - {from: R.held_out, to: R.value, type: ring, weight: 1}   # relay k -> relay k+1

gating:
  population: G
  period: 9

probes: [R.held, G.fire]

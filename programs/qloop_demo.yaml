# qloop_demo.yaml: a ~90-neuron gated learning loop in the shape of the paper's circuit
# (the benchmark workload of benchmarks/vm_speed.py).
#
# Nine gates G0..G8 in a ring sequence one loop of nine steps:
#   G0 -> Rn    the LCG picks a random state s in 1..72 and sends it to Ip
#   G1 -> Ip    the one-hot layer sends state s through the plastic Q-table to Op
#   G3 -> Wu    Wu computes dy = target - Q(s, a) for both actions
#   G4 -> Op    Op takes dy into trace y1
#   G6 -> Ip    Ip sends s again; the spike arrives with y1 set, and the paper's rules
#               write Q(s, a) = target in one update
#   G8 -> Op    Op clears y1
# After enough loops every visited column of the Q-table holds Wu's targets.
#
#   ucc run programs/qloop_demo.yaml --updates 200 --agents 100 --out /tmp/qloop
description: gated Q-table writes of random states (seeded LCG per agent)
steps: 900
seed: 1

populations:
  G:
    program: gate.uc        # lint: allow W1605: inhibit: nothing halts this ring
    size: 9
    init: {kick: [1, 0, 0, 0, 0, 0, 0, 0, 0]}
  Rn:
    program: demo/lcg.uc
    size: 1
    init: {x: "(seed * 2654435761) % 8388608"}   # per-agent LCG seed
  Ip:
    program: demo/select.uc
    size: 72
    params: {idx: "i + 1"}                        # state numbers 1..72
  Op:
    program: demo/qout.uc
    size: 2
  Wu:
    program: demo/wu.uc
    size: 2
    params: {target: [40, -90]}

connections:
  - {from: G.fire, to: G.prev, type: ring, weight: 1}
  - {from: G.fire, to: Rn.gate, type: dense, pre: [0], weight: 1}
  - {from: Rn.state_out, to: Ip.sel, type: dense, weight: 1}
  - {from: G.fire, to: Ip.gate, type: dense, pre: [1, 6], weight: 1}
  - name: qtable
    from: Ip.s
    to: Op.q
    type: dense
    weight: -127
    learning:
      rule: ["dt = 2*u0*y1 - u0*t", "dw = 2^-1*x0*t"]
  - {from: Op.q_out, to: Wu.q, type: one_to_one, weight: 1}   # lint: allow W1602: Ip is one-hot: q is one weight
  - {from: G.fire, to: Wu.gate, type: dense, pre: [3], weight: 1}
  - {from: Wu.dy_out, to: Op.dy, type: one_to_one, weight: 1}
  - {from: G.fire, to: Op.set, type: dense, pre: [4], weight: 1}
  - {from: G.fire, to: Op.clear, type: dense, pre: [8], weight: 1}

gating:
  population: G
  period: 9

policy:
  connection: qtable

probes: [Op.last_q, Rn.x]

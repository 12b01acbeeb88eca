# qwrite.yaml: the paper's trick for setting a Q-value with two Hebbian rules.
#
# Ip (4 one-hot inputs) reaches Op (2 outputs) through a plastic 2x4 Q-table with
#     dt = 2*u0*y1 - u0*t        (the tag becomes 2*y1 every step)
#     dw = 2^-1*x0*t             (the weight of the spiking input gains t/2 = y1)
# Step 0: Op takes dy = target - old into trace y1 (gate `set`).  Step 1: input 2
# spikes.  Step 2: the spike arrives (x0 = 1 on column 2), and the learning engine
# writes old + y1 = target into Q[0, 2] and Q[1, 2]; nothing else changes.
#
#   ucc run programs/qwrite.yaml --out /tmp/qwrite
description: write a target value into one weight in one update
steps: 4

populations:
  Ip:
    program: demo/onehot.uc
    size: 4
  Op:
    program: demo/qout.uc   # lint: allow W1605 W1606: 4 steps: y1 is never cleared; the probe is last_q
    size: 2

connections:
  - name: qtable
    from: Ip.s
    to: Op.q
    type: dense
    weight: -127                       # the paper's Q-value initialisation
    learning:
      rule:
        - "dt = 2*u0*y1 - u0*t"
        - "dw = 2^-1*x0*t"
      rounding: nearest

inject:
  - {step: 0, to: Op.set, value: 1}
  - {step: 0, to: Op.dy, value: 50}    # -127 + 50 = -77 after the update
  - {step: 1, to: Ip.go, neurons: [2], value: 1}

policy:
  connection: qtable

probes: [Op.last_q]

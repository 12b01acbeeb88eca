# W1601: the rule reads y1 of recv.uc, which never executes 'trace'
populations:
  D: {program: drv.uc, size: 2}
  X: {program: recv.uc, size: 2}
connections:
  - {from: D.o, to: X.drive, type: one_to_one, weight: 1}
  - from: D.o
    to: X.wide
    type: dense
    weight: 1
    learning:
      rule: "dw = 2^-2*x0*y1"     # warning[W1601]
probes: [X.s, X.o]

# W1605: X.wide is read but nothing reaches it; Y.wide too, but the host feeds it (allowed)
# W1606: X sends on o, which nothing reads; W1607: nothing reads population X
populations:
  D: {program: drv.uc, size: 2}
  X:                      # warning[W1607]
    program: recv.uc      # warning[W1605] warning[W1606]
    size: 2
  Y:
    program: recv.uc      # lint: allow W1605
    size: 2
connections:
  - {from: D.o, to: X.drive, type: one_to_one, weight: 1}
  - {from: D.o, to: Y.drive, type: one_to_one, weight: 1}
probes: [Y.o]

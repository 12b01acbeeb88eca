# W1608: probes of values that never change
populations:
  D: {program: drv.uc, size: 2}
  X: {program: recv.uc, size: 2}
connections:
  - {from: D.o, to: X.drive, type: one_to_one, weight: 1}
  - {from: X.o, to: X.wide, type: one_to_one, weight: 1}
probes:
  - X.s
  - D.k           # warning[W1608]
  - X.spare       # warning[W1608]
  - X.o


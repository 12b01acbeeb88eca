# nothing to warn about: every port is fed, every output read, every population probed
populations:
  D: {program: drv.uc, size: 1}
  X: {program: recv.uc, size: 3}
connections:
  - {from: D.o, to: X.drive, type: dense, weight: 1}
  - {from: D.o, to: X.wide, type: dense, weight: -3}
inject:
  - {step: 0, to: X.wide, value: 5}
probes: [X.s, X.o]

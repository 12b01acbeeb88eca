# W1609: nine neurons on a chip of two four-neuron cores need three cores
profile: two_core.toml
populations:
  D: {program: drv.uc, size: 1}
  X: {program: recv.uc, size: 8}    # warning[W1609]
connections:
  - {from: D.o, to: X.drive, type: dense, weight: 1}
  - {from: D.o, to: X.wide, type: dense, weight: -3}
inject:
  - {step: 0, to: X.wide, value: 5}
probes: [X.s, X.o]

# W1602: 3 synapses x |w| 2 x payload 0..600 = 3600 into a port declared -1000..1000
# W1603: |w| 2 x payload of any i24 value (big.uc's LCG) leaves the accumulator's range
populations:
  D: {program: drv.uc, size: 3}
  B: {program: big.uc, size: 2}
  X: {program: recv.uc, size: 2}
connections:
  - {from: D.o, to: X.drive, type: dense, weight: 2}    # warning[W1602]
  - {from: B.o, to: X.wide, type: one_to_one, weight: 2}    # warning[W1603]
probes: [X.s, X.o]

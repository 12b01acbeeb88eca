# nothing to warn about, by the ranges the network gives each population (flow.py):
# * R1 and R2 (hold.uc) declare `held` i24 but only store S's -1..1, so 8 x R2.o fits
#   T.narrow's -8..8 and 100 x R2.o the accumulator (W1602 and W1603 twice if each
#   program is taken alone, tests/cli/test_netlint_programs.py);
# * T.dy gets K.o, which clip.uc clips to -64..63: trace(1, dy) fits (W1604 alone);
# * K.spare is sent only when loud = 1, and K keeps the default 0 (W1606 alone).
populations:
  S: {program: sign.uc, size: 1}
  R1: {program: hold.uc, size: 1}
  R2: {program: hold.uc, size: 1}
  K: {program: clip.uc, size: 1}
  T: {program: settrace.uc, size: 1}
connections:
  - {from: S.o, to: R1.value, type: dense, weight: 1}
  - {from: R1.o, to: R2.value, type: dense, weight: 1}
  - {from: R2.o, to: T.narrow, type: dense, weight: 8}
  - {from: R2.o, to: K.x, type: dense, weight: 100}
  - {from: K.o, to: T.dy, type: dense, weight: 1}
inject:
  - {step: 0, to: R1.store, value: 1}
  - {step: 1, to: R2.store, value: 1}
probes: [T.o]

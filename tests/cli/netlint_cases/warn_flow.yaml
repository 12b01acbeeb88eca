# clean_flow.yaml with two changes, each found through the same ranges (flow.py):
# W1602: R2.o goes into T.narrow (-8..8) with weight 9: -9..9;
# W1606: K's loud is 1, so it sends on spare, which nothing reads.
populations:
  S: {program: sign.uc, size: 1}
  R1: {program: hold.uc, size: 1}
  R2: {program: hold.uc, size: 1}
  K:
    program: clip.uc      # warning[W1606]
    size: 1
    params: {loud: 1}
  T: {program: settrace.uc, size: 1}
connections:
  - {from: S.o, to: R1.value, type: dense, weight: 1}
  - {from: R1.o, to: R2.value, type: dense, weight: 1}
  - {from: R2.o, to: T.narrow, type: dense, weight: 9}    # warning[W1602]
  - {from: R2.o, to: K.x, type: dense, weight: 100}
  - {from: K.o, to: T.dy, type: dense, weight: 1}
inject:
  - {step: 0, to: R1.store, value: 1}
  - {step: 1, to: R2.store, value: 1}
probes: [T.o]
